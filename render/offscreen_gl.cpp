#include "render/offscreen_gl.hpp"

#include <malloc.h>
#include <string>

#include "render/gl_api.hpp"

namespace efgsim::render {
namespace {

unsigned renderbuffer(int samples, GLenum format, int w, int h) {
  GLuint rb = 0;
  glGenRenderbuffers(1, &rb);
  glBindRenderbuffer(GL_RENDERBUFFER, rb);
  if (samples > 0)
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, w, h);
  else
    glRenderbufferStorage(GL_RENDERBUFFER, format, w, h);
  return rb;
}

unsigned framebuffer(unsigned color, unsigned depth) {
  GLuint fb = 0;
  glGenFramebuffers(1, &fb);
  glBindFramebuffer(GL_FRAMEBUFFER, fb);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
  if (depth)
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw RenderError("an offscreen framebuffer is incomplete");
  return fb;
}

// llvmpipe's draw module allocates the shaded vertices of every glDrawArrays and frees them
// after it; glibc returned the freed top of the heap to the kernel each time (systrim) and the
// next draw faulted the pages in again: page faults, brk and memmove were most of the drawing
// thread's time (perf), the scene's stage 21-27 ms a frame at 1280x720 against 5-8 ms with
// this (docs/results/performance.md "Rendering"). Freed memory stays in the heap up to 64 MiB,
// and blocks up to 16 MiB come from it rather than from mmap (whose pages fault in anew each
// time). Process-wide; set once, by the first context; the pixels are the same.
void keepFreedMemory() {
  static const bool done = [] {
    mallopt(M_MMAP_THRESHOLD, 16 << 20);
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
    return true;
  }();
  (void)done;
}

}  // namespace

OffscreenGl::OffscreenGl(int width, int height, GlBackend backend) : w_(width), h_(height) {
  if (w_ < 16 || h_ < 16 || w_ > 8192 || h_ > 8192)
    throw RenderError("image size must be between 16x16 and 8192x8192");
  keepFreedMemory();
  ctx_ = makeGlContext(backend, w_, h_);
  // 4x is llvmpipe's maximum (GL_MAX_SAMPLES); lines are anti-aliased by coverage.
  // One sample per pixel: lines carry their own analytic coverage (Painter), which costs a
  // fraction of llvmpipe's 4x multisampling; the stencil keeps every shape from blending a
  // pixel twice.
  msColor_ = renderbuffer(0, GL_RGBA8, w_, h_);
  rsColor_ = renderbuffer(0, GL_DEPTH24_STENCIL8, w_, h_);
  ms_ = framebuffer(msColor_, rsColor_);
}

OffscreenGl::~OffscreenGl() {
  if (!ctx_) return;
  ctx_->makeCurrent();
  glDeleteFramebuffers(1, &ms_);
  const GLuint rbs[] = {msColor_, rsColor_};
  glDeleteRenderbuffers(2, rbs);
}

void OffscreenGl::begin(float r, float g, float b) {
  ctx_->makeCurrent();
  glBindFramebuffer(GL_FRAMEBUFFER, ms_);
  glViewport(0, 0, w_, h_);
  glClearColor(r, g, b, 1.0f);
  glClearStencil(0);
  // Depth too, though nothing tests it: the stencil alone is a masked write into the
  // combined depth-stencil buffer (read, merge, write), the whole buffer a plain fill
  // (llvmpipe: 0.70 -> 0.40 ms a frame at 1280x720; frames byte-identical).
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
}

void OffscreenGl::read(std::vector<std::uint8_t>& rgba) {
  // The rows stay bottom first.
  glBindFramebuffer(GL_READ_FRAMEBUFFER, ms_);
  rgba.resize(static_cast<std::size_t>(w_) * h_ * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w_, h_, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  if (glGetError() != GL_NO_ERROR) throw RenderError("reading the frame back failed");
}

}  // namespace efgsim::render
