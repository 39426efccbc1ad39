// `efgsim view`'s command line as a user types it (the API is tests/view_test.cpp): where it
// listens. `localhost` listens on 127.0.0.1 and prints that address; a name or a malformed
// address is bad input (exit 2, --bind named), refused before a socket is opened.
#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <iterator>
#include <string>

#include "tests/child_process.hpp"
#include "tests/fault_support.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using namespace efgsim::test;

namespace {

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST(ViewCli, ANameOrAMalformedBindAddressIsBadInput) {
  const fs::path dir = freshDir("view-bind");
  fs::create_directories(dir);
  for (const char* bind : {"example.org", "127.0.0.256", "::g", ""}) {
    const Ended e = wait(start({EFGSIM_BINARY, "view", scenepath("translational_joint.toml"),
                                "--bind", bind, "--port", "0"},
                               dir / "log"));
    EXPECT_TRUE(e.exited && e.status == 2) << bind << ": " << e.output << " signal " << e.signal;
    EXPECT_TRUE(has(e.output, std::string("--bind ") + bind)) << e.output;
    EXPECT_TRUE(has(e.output, "numeric IPv4 or IPv6")) << e.output;
  }
  fs::remove_all(dir);
}

// localhost is 127.0.0.1, and any address of 127.0.0.0/8 is this machine only: no warning.
TEST(ViewCli, LocalhostListensOn127001AndLoopbackGetsNoWarning) {
  const fs::path dir = freshDir("view-localhost");
  fs::create_directories(dir);
  for (const auto& [bind, url] :
       {std::pair{"localhost", "http://127.0.0.1:"}, std::pair{"127.0.0.2", "http://127.0.0.2:"}}) {
    const fs::path log = dir / (std::string(bind) + ".log");
    const Child c = start({EFGSIM_BINARY, "view", scenepath("translational_joint.toml"), "--bind",
                           bind, "--port", "0", "--size", "320x240"},
                          log);
    const bool listening = waitFor(c, [&] { return has(readAll(log), "?token="); });
    const std::string printed = readAll(log);
    ::kill(c.pid, SIGTERM);
    const Ended e = wait(c);
    ASSERT_TRUE(listening) << bind << ": " << e.output;
    EXPECT_TRUE(has(printed, url)) << printed;
    EXPECT_FALSE(has(printed, "warning: serving on")) << printed;
    EXPECT_TRUE(e.exited && e.status == 0) << e.output << " signal " << e.signal;
  }
  fs::remove_all(dir);
}
