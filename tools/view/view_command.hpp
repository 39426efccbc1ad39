#pragma once
// `efgsim view SCENE`: the inspect session live in a browser (docs/view.md). Serves the page,
// prints its address with a random token, and runs until Ctrl-C.
#include <string>
#include <vector>

namespace efgsim {

struct ViewCommandOptions {
  std::string scene;
  std::vector<std::string> sets;
  std::string bind = "127.0.0.1";
  int port = 0;  // 0: a free port
  std::string size = "1280x720";
  std::string gl = "auto";
  double fps = 30.0;
};

// Exit status: 0 after Ctrl-C or SIGTERM, 2 bad options or scene (SceneError is thrown), 1 the
// address cannot be bound or no GL context can be made.
int runView(const ViewCommandOptions& o);

// 32 random bytes from the kernel, as 64 hex digits.
std::string randomToken();

}  // namespace efgsim
