#include "render/gl_context.hpp"

#include <cstdlib>

#include "render/gl_api.hpp"

namespace efgsim::render {

std::optional<GlBackend> parseGlBackend(std::string_view text) {
  if (text == "auto") return GlBackend::Auto;
  if (text == "egl") return GlBackend::Egl;
  if (text == "osmesa") return GlBackend::OsMesa;
  return std::nullopt;
}

const char* glBackendName(GlBackend b) {
  switch (b) {
    case GlBackend::Egl:
      return "egl";
    case GlBackend::OsMesa:
      return "osmesa";
    case GlBackend::Auto:
      break;
  }
  return "auto";
}

std::string GlContext::renderer() const {
  auto text = [](GLenum name) {
    const GLubyte* s = glGetString(name);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return text(GL_RENDERER) + ", OpenGL " + text(GL_VERSION);
}

void preferInlineRasterizer() {
  ::setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);
}

std::unique_ptr<GlContext> makeGlContext(GlBackend b, int width, int height) {
  std::unique_ptr<GlContext> ctx;
  if (b == GlBackend::Egl) {
    ctx = makeEglContext();
    ctx->setDescription("egl");
  } else if (b == GlBackend::OsMesa) {
    ctx = makeOsMesaContext(width, height);
    ctx->setDescription("osmesa");
  } else {
    // EGL first: it is Mesa's maintained headless path (OSMesa is gone after Mesa 25.1) and it
    // reaches a GPU's driver; OSMesa when EGL has no display or context here.
    try {
      ctx = makeEglContext();
      ctx->setDescription("egl (auto)");
    } catch (const GlUnavailable& egl) {
      try {
        ctx = makeOsMesaContext(width, height);
      } catch (const GlUnavailable& osmesa) {
        throw GlUnavailable(GlBackend::Auto,
                            std::string("no OpenGL context: ") + egl.what() + "; " + osmesa.what());
      }
      ctx->setDescription(std::string("osmesa (auto; ") + egl.what() + ")");
    }
  }
  return ctx;
}

}  // namespace efgsim::render
