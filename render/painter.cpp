#include "render/painter.hpp"

#include <cmath>
#include <string>

#include "render/gl_api.hpp"
#include "render/offscreen_gl.hpp"

namespace efgsim::render {
namespace {

const char* kVertex = R"(#version 330 core
layout(location = 0) in vec2 pos;
layout(location = 1) in vec4 col;
layout(location = 2) in vec2 dist;  // distance across the stroke, half extent [pixels]
uniform vec2 scale;  // 2 / size
out vec4 vcol;
out vec2 vdist;
// (the fragment shader's `interior` selects the pass: fully covered fragments first)
void main() {
  gl_Position = vec4(pos.x * scale.x - 1.0, 1.0 - pos.y * scale.y, 0.0, 1.0);
  vcol = col;
  vdist = dist;
})";
const char* kFragment = R"(#version 330 core
in vec4 vcol;
in vec2 vdist;
uniform int interior;  // 1: only fully covered fragments (the first pass of a shape)
out vec4 frag;
void main() {
  float cover = clamp(vdist.y + 0.5 - abs(vdist.x), 0.0, 1.0);
  if (cover <= 0.0) discard;  // leaves the stencil to the shape's other pieces
  if (interior == 1 && cover < 1.0) discard;
  frag = vec4(vcol.rgb, vcol.a * cover);
})";
constexpr float kSolid = 1e6f;  // half extent of solid fills

unsigned compile(GLenum kind, const char* src) {
  const GLuint s = glCreateShader(kind);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw RenderError(std::string("shader compilation failed: ") + log);
  }
  return s;
}

constexpr float kPi = 3.14159265358979f;

}  // namespace

Painter::Painter() {
  const GLuint vs = compile(GL_VERTEX_SHADER, kVertex), fs = compile(GL_FRAGMENT_SHADER, kFragment);
  program_ = glCreateProgram();
  glAttachShader(program_, vs);
  glAttachShader(program_, fs);
  glLinkProgram(program_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program_, GL_LINK_STATUS, &ok);
  if (!ok) throw RenderError("shader program link failed");
  scaleLoc_ = glGetUniformLocation(program_, "scale");
  interiorLoc_ = glGetUniformLocation(program_, "interior");
  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &vbo_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 8 * sizeof(float), nullptr);
  glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 8 * sizeof(float),
                        reinterpret_cast<void*>(2 * sizeof(float)));
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, 8 * sizeof(float),
                        reinterpret_cast<void*>(6 * sizeof(float)));
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glEnableVertexAttribArray(2);
  glBindVertexArray(0);
}

Painter::~Painter() {
  glDeleteBuffers(1, &vbo_);
  glDeleteVertexArrays(1, &vao_);
  glDeleteProgram(program_);
}

void Painter::vertex(Point p, Color c, float d, float e) {
  v_.insert(v_.end(), {p.x, p.y, c.r, c.g, c.b, c.a, d, e});
}

void Painter::tri(Point a, Point b, Point c, Color col) {
  for (const Point& p : {a, b, c}) vertex(p, col, 0.0f, kSolid);
}

void Painter::beginShape() {
  shapeStart_ = static_cast<int>(v_.size() / 8);
}
void Painter::endShape() {
  const int end = static_cast<int>(v_.size() / 8);
  if (end > shapeStart_) shapes_.emplace_back(shapeStart_, end);
}

// A disc as a fan whose rim lies one pixel outside r, with d the distance from the centre.
static void discInto(std::vector<float>& v, Point c, float r, Color col) {
  const float R = r + 1.0f;
  const int n = std::max(12, static_cast<int>(R * 1.2f));
  auto put = [&](Point p, float d) {
    v.insert(v.end(), {p.x, p.y, col.r, col.g, col.b, col.a, d, r});
  };
  for (int i = 0; i < n; ++i) {
    const float a0 = 2 * kPi * static_cast<float>(i) / static_cast<float>(n),
                a1 = 2 * kPi * static_cast<float>(i + 1) / static_cast<float>(n);
    put(c, 0.0f);
    put({c.x + R * std::cos(a0), c.y + R * std::sin(a0)}, R);
    put({c.x + R * std::cos(a1), c.y + R * std::sin(a1)}, R);
  }
}

// Quads along the segments, reaching one pixel past the stroke's half width h, with d the
// signed distance across the stroke.
void Painter::segments(const std::vector<Point>& p, float h, Color c) {
  const float H = h + 1.0f;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const float dx = p[i + 1].x - p[i].x, dy = p[i + 1].y - p[i].y;
    const float len = std::hypot(dx, dy);
    if (len <= 0.0f) continue;
    const float nx = -dy / len * H, ny = dx / len * H;
    const Point a{p[i].x + nx, p[i].y + ny}, b{p[i].x - nx, p[i].y - ny};
    const Point e{p[i + 1].x + nx, p[i + 1].y + ny}, f{p[i + 1].x - nx, p[i + 1].y - ny};
    vertex(a, c, H, h);
    vertex(b, c, -H, h);
    vertex(e, c, H, h);
    vertex(b, c, -H, h);
    vertex(f, c, -H, h);
    vertex(e, c, H, h);
  }
}

void Painter::disc(Point c, float r, Color col) {
  beginShape();
  discInto(v_, c, r, col);
  endShape();
}

void Painter::polyline(const std::vector<Point>& p, float width, Color c) {
  beginShape();
  const float h = 0.5f * width;
  segments(p, h, c);
  // Round joins and caps: a disc at every vertex where the direction turns, and at both ends.
  for (std::size_t i = 0; i < p.size(); ++i) {
    bool turn = i == 0 || i + 1 == p.size();
    if (!turn) {
      const float ax = p[i].x - p[i - 1].x, ay = p[i].y - p[i - 1].y;
      const float bx = p[i + 1].x - p[i].x, by = p[i + 1].y - p[i].y;
      turn = std::abs(ax * by - ay * bx) > 1e-3f * (std::hypot(ax, ay) * std::hypot(bx, by));
    }
    if (turn) discInto(v_, p[i], h, c);
  }
  endShape();
}

// A solid fill with an anti-aliased one-pixel outline of the same colour (one shape: the fill
// is drawn first and owns its pixels, the outline adds the soft edge outside).
void Painter::polygon(const std::vector<Point>& q, Color c) {
  beginShape();
  for (std::size_t i = 1; i + 1 < q.size(); ++i) tri(q[0], q[i], q[i + 1], c);
  std::vector<Point> ring = q;
  ring.push_back(q.front());
  segments(ring, 0.5f, c);
  endShape();
}

void Painter::arrow(Point from, Point to, float width, Color c) {
  const float dx = to.x - from.x, dy = to.y - from.y, len = std::hypot(dx, dy);
  if (len < 1.0f) return;
  const float ux = dx / len, uy = dy / len, head = std::min(4.0f * width, 0.5f * len);
  const Point base{to.x - ux * head, to.y - uy * head};
  polyline({from, base}, width, c);
  polygon({to,
           {base.x - uy * head * 0.6f, base.y + ux * head * 0.6f},
           {base.x + uy * head * 0.6f, base.y - ux * head * 0.6f}},
          c);
}

void Painter::arcArrow(Point c, float r, float a0, float a1, float width, Color col) {
  std::vector<Point> pts;
  const int n = 32;
  for (int i = 0; i <= n; ++i) {
    const float a = a0 + (a1 - a0) * static_cast<float>(i) / static_cast<float>(n);
    pts.push_back({c.x + r * std::cos(a), c.y - r * std::sin(a)});  // y down on screen
  }
  polyline(pts, width, col);
  const float dir = a1 > a0 ? 1.0f : -1.0f;
  const Point tip = pts.back();
  const float tx = -std::sin(a1) * dir, ty = -std::cos(a1) * dir;  // screen tangent at a1
  const float head = 4.0f * width;
  polygon({{tip.x + tx * head, tip.y + ty * head},
           {tip.x - ty * head * 0.6f, tip.y + tx * head * 0.6f},
           {tip.x + ty * head * 0.6f, tip.y - tx * head * 0.6f}},
          col);
}

void Painter::flush(int w, int h) {
  if (v_.empty()) return;
  glUseProgram(program_);
  glUniform2f(scaleLoc_, 2.0f / static_cast<float>(w), 2.0f / static_cast<float>(h));
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v_.size() * sizeof(float)), v_.data(),
               GL_STREAM_DRAW);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glEnable(GL_STENCIL_TEST);
  glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
  int id = 0;
  for (const auto& [b, e] : shapes_) {
    if (++id == 256) {  // stencil values are 8 bits: start over on a cleared stencil
      glClear(GL_STENCIL_BUFFER_BIT);
      id = 1;
    }
    glStencilFunc(GL_NOTEQUAL, id, 0xFF);  // each pixel once per shape
    // The fully covered pixels first, so that where pieces overlap (a segment's soft edge over
    // its neighbour's interior at a bend) the interior wins; then the soft edges.
    glUniform1i(interiorLoc_, 1);
    glDrawArrays(GL_TRIANGLES, b, e - b);
    glUniform1i(interiorLoc_, 0);
    glDrawArrays(GL_TRIANGLES, b, e - b);
  }
  glDisable(GL_STENCIL_TEST);
  glBindVertexArray(0);
  v_.clear();
  shapes_.clear();
}

}  // namespace efgsim::render
