// The corpus of bad scenes (tests/bad_scenes): every file must be refused with the error its
// header names, in the loader (key path, file:line:column or the --set, message) and through
// the command (exit status 2, the same location and key, nothing written). Absurd sizes must
// be refused before anything proportional to them is allocated: the largest single
// allocation while a bad scene is read stays small.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include "engine/dynamics.hpp"
#include "tools/scene/run_setup.hpp"
#include "tools/scene/scene_loader.hpp"

// The largest single allocation while watching. (GCC cannot see that this operator new and
// delete are a malloc/free pair.)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<bool> gWatching{false};
std::atomic<std::size_t> gLargest{0};
}  // namespace
void* operator new(std::size_t n) {
  if (gWatching) {
    std::size_t cur = gLargest.load();
    while (n > cur && !gLargest.compare_exchange_weak(cur, n)) {
    }
  }
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace {

namespace fs = std::filesystem;
using namespace efgsim;

constexpr std::size_t kMaxAllocation = 1u << 20;  // far below any refused size

struct BadScene {
  fs::path file;
  std::string what, key, at, message;
  std::vector<std::string> sets;
};

std::string headerValue(const std::string& line, const std::string& tag) {
  if (line.rfind(tag, 0) != 0) return {};
  std::string v = line.substr(tag.size());
  v.erase(0, v.find_first_not_of(' '));
  return v;
}

BadScene readHeader(const fs::path& file) {
  BadScene b;
  b.file = file;
  std::ifstream in(file, std::ios::binary);
  for (std::string line; std::getline(in, line) && line.rfind("# ", 0) == 0;) {
    if (line.rfind("# Bad scene:", 0) == 0) b.what = headerValue(line, "# Bad scene:");
    if (line.rfind("# expect-key:", 0) == 0) b.key = headerValue(line, "# expect-key:");
    if (line.rfind("# expect-at:", 0) == 0) b.at = headerValue(line, "# expect-at:");
    if (line.rfind("# expect-message:", 0) == 0) b.message = headerValue(line, "# expect-message:");
    if (line.rfind("# set:", 0) == 0) b.sets.push_back(headerValue(line, "# set:"));
  }
  return b;
}

std::vector<fs::path> corpus() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(fs::path(EFGSIM_SOURCE_DIR) / "tests" / "bad_scenes"))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

// The location the header promises: "L:C" in the file, "L" (the line; syntax errors whose
// column is toml++'s choice), or "--set" (the assignment at fault).
std::string expectedLocation(const BadScene& b) {
  if (b.at == "--set") return "--set " + b.sets.back();
  return b.file.string() + ":" + b.at + (b.at.find(':') == std::string::npos ? ":" : "");
}

bool locationMatches(const std::string& location, const BadScene& b) {
  const std::string want = expectedLocation(b);
  return want.back() == ':' ? location.rfind(want, 0) == 0 : location == want;
}

// What efgsim does with a scene before it solves: load, build, and for motion the dynamics
// and the simulator (generalized-alpha refuses dt = "auto" and Lagrange supports there).
void loadAndBuild(const BadScene& b) {
  const Scene scene = loadScene(b.file.string(), b.sets);
  const Model model = buildModel(scene);
  if (model.solver.kind == SolverKind::Dynamic) buildSimulator(scene, buildDynamics(scene, model));
}

std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

class BadScenes : public testing::TestWithParam<fs::path> {};

TEST_P(BadScenes, LoaderRefusesWithTheNamedError) {
  const BadScene b = readHeader(GetParam());
  ASSERT_FALSE(b.at.empty()) << b.file << ": no '# expect-at:' header";
  ASSERT_FALSE(b.message.empty()) << b.file << ": no '# expect-message:' header";
  gLargest = 0;
  gWatching = true;
  try {
    loadAndBuild(b);
    gWatching = false;
    ADD_FAILURE() << b.file << " (" << b.what << ") was accepted";
  } catch (const SceneError& e) {
    gWatching = false;
    EXPECT_TRUE(locationMatches(e.location, b))
        << "expected at " << expectedLocation(b) << ": " << e.what();
    EXPECT_EQ(e.key, b.key) << e.what();
    EXPECT_NE(e.message.find(b.message), std::string::npos)
        << "expected '" << b.message << "' in: " << e.what();
  }
  gWatching = false;
  EXPECT_LT(gLargest.load(), kMaxAllocation)
      << "a single allocation of " << gLargest.load() << " bytes before " << b.file.filename()
      << " was refused";
}

TEST_P(BadScenes, CommandExitsTwoWritesNothingAndSaysWhere) {
  const BadScene b = readHeader(GetParam());
  const fs::path out = fs::temp_directory_path() /
                       ("efgsim-bad-" + b.file.stem().string() + "-" + std::to_string(::getpid()));
  fs::remove_all(out);
  std::string cmd = std::string(EFGSIM_BINARY) + " run " + shellQuote(b.file.string()) + " --out " +
                    shellQuote(out.string());
  for (const auto& s : b.sets) cmd += " --set " + shellQuote(s);
  cmd += " 2>&1";
  std::string output;
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) output.append(buf, n);
  const int st = pclose(p);
  ASSERT_TRUE(WIFEXITED(st)) << output;
  EXPECT_EQ(WEXITSTATUS(st), 2) << output;
  // "efgsim: LOCATION: KEY: message", as the loader said it.
  const std::string prefix = "efgsim: ";
  ASSERT_EQ(output.rfind(prefix, 0), 0u) << output;
  const std::string rest = output.substr(prefix.size());
  const std::string keyPart = b.key.empty() ? "" : ": " + b.key + ": ";
  const std::size_t keyAt = b.key.empty() ? rest.find(": ") : rest.find(keyPart);
  ASSERT_NE(keyAt, std::string::npos) << output;
  EXPECT_TRUE(locationMatches(rest.substr(0, keyAt), b))
      << "expected at " << expectedLocation(b) << ":\n"
      << output;
  EXPECT_NE(rest.find(b.message), std::string::npos) << output;
  EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << "one line:\n" << output;
  // Nothing written: the directory may exist (its check comes first only for good scenes).
  if (fs::exists(out)) {
    EXPECT_TRUE(fs::is_empty(out)) << out;
  }
  fs::remove_all(out);
}

std::string caseName(const testing::TestParamInfo<fs::path>& info) {
  std::string n = info.param.stem().string();
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadScenes, testing::ValuesIn(corpus()), caseName);

TEST(BadScenesCorpus, HasAtLeastFortyCasesEachDescribed) {
  const auto files = corpus();
  EXPECT_GE(files.size(), 40u);
  for (const auto& f : files) {
    const BadScene b = readHeader(f);
    EXPECT_FALSE(b.what.empty()) << f << ": no '# Bad scene:' line";
    EXPECT_TRUE(b.at == "--set" || std::isdigit(static_cast<unsigned char>(b.at[0]))) << f;
    EXPECT_EQ(b.at == "--set", !b.sets.empty()) << f;
  }
}

}  // namespace
