// Faults while writing for the later commands (issue 18; docs/reliability.md, "Faults while
// writing"): inspect's `save` and `snap`, and the study's outputs, under a file-size limit
// (ulimit -f) and on a full disk (a small tmpfs). As for `run` and `render`
// (tests/output_faults_test.cpp): a message naming the file and the reason, exit status 1, no
// temporary left and nothing half written under a final name.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "tests/child_process.hpp"
#include "tests/fault_support.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using namespace efgsim::test;

namespace {

Ended efgsim(const std::vector<std::string>& args, const fs::path& log, long limitKiB = 0) {
  std::vector<std::string> argv{EFGSIM_BINARY};
  argv.insert(argv.end(), args.begin(), args.end());
  return wait(start(argv, log, limitKiB));
}

// An inspect script of the joint scene: ten steps, then `command` writing into `out`.
Ended inspect(const fs::path& dir, const std::string& command, long limitKiB = 0) {
  const fs::path script = dir / "script";
  std::ofstream(script) << "step 10\n" << command << "\n";
  return efgsim({"inspect", scenepath("translational_joint.toml"), "--script", script.string()},
                dir / "log", limitKiB);
}

// The checkpoint is about 20 KB and the 640x360 snapshot about 10 KB: neither fits in 4 KiB.
const std::vector<std::pair<std::string, std::string>> kWrites = {
    {"save", "ck.json"}, {"snap", "shot.png --size 640x360"}};

}  // namespace

TEST(SessionFaults, SaveAndSnapUnderAFileSizeLimitWriteNothing) {
  const fs::path dir = freshDir("session-limit"), out = dir / "out";
  for (const auto& [command, args] : kWrites) {
    fs::create_directories(out);
    const std::string file = args.substr(0, args.find(' '));
    const Ended e = inspect(dir, command + " " + (out / args).string(), 4);
    EXPECT_TRUE(e.exited && e.status == 1) << e.output << " signal " << e.signal;
    EXPECT_TRUE(has(e.output, "script:2: " + command + ": cannot write")) << e.output;
    EXPECT_TRUE(has(e.output, file)) << e.output;
    EXPECT_TRUE(has(e.output, "File too large")) << e.output;
    EXPECT_TRUE(filesIn(out).empty()) << command << ": " << filesIn(out).front();
    fs::remove_all(out);
  }
  fs::remove_all(dir);
}

TEST(SessionFaults, SaveAndSnapOnAFullDiskWriteNothing) {
  const fs::path dir = freshDir("session-full");
  for (const auto& [command, args] : kWrites) {
    SmallTmpfs disk(dir / "disk", "4k");
    if (!disk.mounted) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
    const Ended e = inspect(dir, command + " " + (disk.dir / args).string());
    EXPECT_TRUE(e.exited && e.status == 1) << e.output << " signal " << e.signal;
    EXPECT_TRUE(has(e.output, "script:2: " + command + ": cannot write")) << e.output;
    EXPECT_TRUE(has(e.output, args.substr(0, args.find(' ')))) << e.output;
    EXPECT_TRUE(has(e.output, "No space left on device")) << e.output;
    EXPECT_TRUE(filesIn(disk.dir).empty()) << command << ": " << filesIn(disk.dir).front();
  }
  fs::remove_all(dir);
}

namespace {

// A study of the cantilever at 11 and 21 nodes into `out`.
Ended study(const fs::path& out, const fs::path& log, long limitKiB = 0) {
  return efgsim({"study", scenepath("cantilever.toml"), "--vary",
                 "beam.cantilever.discretization.nodes=11,21", "--metric", "cantilever.end.v",
                 "--no-plots", "-o", out.string()},
                log, limitKiB);
}

// After a failed study: no temporary anywhere in it, every JSON file whole, and the tables
// committed together (study.csv and study.md both or neither).
void expectStudyWholeOrAbsent(const fs::path& out) {
  EXPECT_TRUE(leftovers(out, true).empty()) << leftovers(out, true).front();
  std::error_code ec;
  if (fs::is_directory(out, ec))
    for (const auto& f : fs::recursive_directory_iterator(out))
      if (f.path().extension() == ".json") {
        EXPECT_NO_THROW(readJson(f.path())) << f.path();
      }
  EXPECT_EQ(fs::exists(out / "study.csv"), fs::exists(out / "study.md"));
}

}  // namespace

// 1 KiB: the case files (about 400 bytes) fit, study.md (about 1.2 KB) does not: neither table
// is written, and the cases stay for --collect.
TEST(StudyFaults, TablesUnderAFileSizeLimitAreWrittenTogetherOrNotAtAll) {
  const fs::path dir = freshDir("study-limit"), out = dir / "st";
  fs::create_directories(dir);
  const Ended e = study(out, dir / "log", 1);
  EXPECT_TRUE(e.exited && e.status == 1) << e.output << " signal " << e.signal;
  EXPECT_TRUE(has(e.output, "cannot write")) << e.output;
  EXPECT_TRUE(has(e.output, "study.md': File too large")) << e.output;
  expectStudyWholeOrAbsent(out);
  EXPECT_FALSE(fs::exists(out / "study.csv"));
  EXPECT_TRUE(fs::exists(out / "cases/case_0000/case.json"));
  EXPECT_TRUE(fs::exists(out / "cases/case_0001/case.json"));
  fs::remove_all(dir);
}

// Disks of 8 to 40 KiB fill at different outputs (the plan, a case's log or case.json, the
// tables): each time the study says which file and why, and leaves only whole files.
TEST(StudyFaults, FullDiskLeavesOnlyWholeFiles) {
  const fs::path dir = freshDir("study-full");
  fs::create_directories(dir);
  int failed = 0;
  for (const char* size : {"8k", "12k", "16k", "24k", "40k"}) {
    SmallTmpfs disk(dir / "disk", size);
    if (!disk.mounted) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
    const Ended e = study(disk.dir / "st", dir / "log");
    ASSERT_TRUE(e.exited) << size << " signal " << e.signal;
    if (e.status != 0) {
      ++failed;
      EXPECT_EQ(e.status, 1) << size << "\n" << e.output;
      EXPECT_TRUE(has(e.output, "No space left on device")) << size << "\n" << e.output;
      // ... naming the file: the study's own output, or the case whose log could not be written.
      EXPECT_TRUE(std::regex_search(
          e.output, std::regex("cannot write '[^']*st/|case [0-9]+ \\([^)]*\\) failed")))
          << size << "\n"
          << e.output;
      // A case that could not write its message exits with its status, not SIGABRT (134:
      // fmt::print's exception on stderr, before messages.hpp).
      EXPECT_FALSE(std::regex_search(e.output, std::regex("failed with status 1[2-9][0-9]")))
          << size << "\n"
          << e.output;
    }
    expectStudyWholeOrAbsent(disk.dir / "st");
  }
  EXPECT_GE(failed, 1) << "no disk was small enough: the test checked nothing";
  fs::remove_all(dir);
}
