#define GL_GLEXT_PROTOTYPES 1
#include "render/painter.hpp"

#include <GL/gl.h>
#include <GL/glext.h>
#include <cmath>
#include <string>

#include "render/offscreen_gl.hpp"

namespace efgsim::render {
namespace {

const char* kVertex = R"(#version 330 core
layout(location = 0) in vec2 pos;
layout(location = 1) in vec4 col;
uniform vec2 scale;  // 2 / size
out vec4 vcol;
void main() {
  gl_Position = vec4(pos.x * scale.x - 1.0, 1.0 - pos.y * scale.y, 0.0, 1.0);
  vcol = col;
})";
const char* kFragment = R"(#version 330 core
in vec4 vcol;
out vec4 frag;
void main() { frag = vcol; })";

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
  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &vbo_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                        reinterpret_cast<void*>(2 * sizeof(float)));
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glBindVertexArray(0);
}

Painter::~Painter() {
  glDeleteBuffers(1, &vbo_);
  glDeleteVertexArrays(1, &vao_);
  glDeleteProgram(program_);
}

void Painter::tri(Point a, Point b, Point c, Color col) {
  for (const Point& p : {a, b, c}) v_.insert(v_.end(), {p.x, p.y, col.r, col.g, col.b, col.a});
}

void Painter::disc(Point c, float r, Color col) {
  const int n = std::max(12, static_cast<int>(r * 1.5f));
  for (int i = 0; i < n; ++i) {
    const float a0 = 2 * kPi * i / n, a1 = 2 * kPi * (i + 1) / n;
    tri(c, {c.x + r * std::cos(a0), c.y + r * std::sin(a0)}, {c.x + r * std::cos(a1), c.y + r * std::sin(a1)}, col);
  }
}

void Painter::polyline(const std::vector<Point>& p, float width, Color c) {
  const float h = 0.5f * width;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const float dx = p[i + 1].x - p[i].x, dy = p[i + 1].y - p[i].y;
    const float len = std::hypot(dx, dy);
    if (len <= 0.0f) continue;
    const float nx = -dy / len * h, ny = dx / len * h;
    const Point a{p[i].x + nx, p[i].y + ny}, b{p[i].x - nx, p[i].y - ny};
    const Point e{p[i + 1].x + nx, p[i + 1].y + ny}, f{p[i + 1].x - nx, p[i + 1].y - ny};
    tri(a, b, e, c);
    tri(b, f, e, c);
  }
  // Round joins and caps: a disc at every vertex where the direction turns, and at both ends.
  for (std::size_t i = 0; i < p.size(); ++i) {
    bool turn = i == 0 || i + 1 == p.size();
    if (!turn) {
      const float ax = p[i].x - p[i - 1].x, ay = p[i].y - p[i - 1].y;
      const float bx = p[i + 1].x - p[i].x, by = p[i + 1].y - p[i].y;
      turn = std::abs(ax * by - ay * bx) > 1e-3f * (std::hypot(ax, ay) * std::hypot(bx, by));
    }
    if (turn) disc(p[i], h, c);
  }
}

void Painter::polygon(const std::vector<Point>& q, Color c) {
  for (std::size_t i = 1; i + 1 < q.size(); ++i) tri(q[0], q[i], q[i + 1], c);
}

void Painter::arrow(Point from, Point to, float width, Color c) {
  const float dx = to.x - from.x, dy = to.y - from.y, len = std::hypot(dx, dy);
  if (len < 1.0f) return;
  const float ux = dx / len, uy = dy / len, head = std::min(4.0f * width, 0.5f * len);
  const Point base{to.x - ux * head, to.y - uy * head};
  polyline({from, base}, width, c);
  polygon({to, {base.x - uy * head * 0.6f, base.y + ux * head * 0.6f},
           {base.x + uy * head * 0.6f, base.y - ux * head * 0.6f}}, c);
}

void Painter::arcArrow(Point c, float r, float a0, float a1, float width, Color col) {
  std::vector<Point> pts;
  const int n = 32;
  for (int i = 0; i <= n; ++i) {
    const float a = a0 + (a1 - a0) * i / n;
    pts.push_back({c.x + r * std::cos(a), c.y - r * std::sin(a)});  // y down on screen
  }
  polyline(pts, width, col);
  const float dir = a1 > a0 ? 1.0f : -1.0f;
  const Point tip = pts.back();
  const float tx = -std::sin(a1) * dir, ty = -std::cos(a1) * dir;  // screen tangent at a1
  const float head = 4.0f * width;
  polygon({{tip.x + tx * head, tip.y + ty * head},
           {tip.x - ty * head * 0.6f, tip.y + tx * head * 0.6f},
           {tip.x + ty * head * 0.6f, tip.y - tx * head * 0.6f}}, col);
}

void Painter::flush(int w, int h) {
  if (v_.empty()) return;
  glUseProgram(program_);
  glUniform2f(scaleLoc_, 2.0f / w, 2.0f / h);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v_.size() * sizeof(float)), v_.data(), GL_STREAM_DRAW);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(v_.size() / 6));
  glBindVertexArray(0);
  v_.clear();
}

}  // namespace efgsim::render
