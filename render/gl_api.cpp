#include "render/gl_api.hpp"

namespace efgsim::gl_fn {

#define EFGSIM_GL_DEFINE(type, name) type name = nullptr;
EFGSIM_GL_FUNCTIONS(EFGSIM_GL_DEFINE)
EFGSIM_GL_OPTIONAL(EFGSIM_GL_DEFINE)
#undef EFGSIM_GL_DEFINE

std::string load(ProcLoader loader) {
  std::string missing;
#define EFGSIM_GL_LOAD(type, name)              \
  name = reinterpret_cast<type>(loader(#name)); \
  if (!name && missing.empty()) missing = #name;
  EFGSIM_GL_FUNCTIONS(EFGSIM_GL_LOAD)
#undef EFGSIM_GL_LOAD
#define EFGSIM_GL_LOAD_OPTIONAL(type, name) name = reinterpret_cast<type>(loader(#name));
  EFGSIM_GL_OPTIONAL(EFGSIM_GL_LOAD_OPTIONAL)
#undef EFGSIM_GL_LOAD_OPTIONAL
  return missing;
}

}  // namespace efgsim::gl_fn
