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

TEST(ViewCli, LocalhostListensOn127001) {
  const fs::path dir = freshDir("view-localhost");
  fs::create_directories(dir);
  const Child c = start({EFGSIM_BINARY, "view", scenepath("translational_joint.toml"), "--bind",
                         "localhost", "--port", "0", "--size", "320x240"},
                        dir / "log");
  const bool listening = waitFor(c, [&] { return has(readAll(dir / "log"), "?token="); });
  const std::string printed = readAll(dir / "log");
  ::kill(c.pid, SIGTERM);
  const Ended e = wait(c);
  ASSERT_TRUE(listening) << e.output;
  EXPECT_TRUE(has(printed, "http://127.0.0.1:")) << printed;
  EXPECT_FALSE(has(printed, "warning: serving on")) << printed;  // loopback: no warning
  EXPECT_TRUE(e.exited && e.status == 0) << e.output << " signal " << e.signal;
  fs::remove_all(dir);
}
