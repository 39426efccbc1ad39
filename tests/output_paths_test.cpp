// Where outputs go (io/output_path.hpp, docs/reliability.md): a symlink's target is written,
// anything that is not a regular file (a FIFO, a device, a directory) is refused and kept, and
// no output name is ever read by a shell. First the rule itself, then every command that
// writes, run as a child process with an argument vector (no shell sees the names either).
// Devices are made with mknod in a scratch directory: never the machine's own /dev files.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>
#include <climits>
#include <fstream>

#include "io/output_path.hpp"
#include "tests/child_process.hpp"
#include "tests/test_support.hpp"
#include "tools/common/output_files.hpp"

namespace fs = std::filesystem;
using efgsim::OutputError;
using efgsim::test::Ended;

namespace {

const std::string kBinary = EFGSIM_BINARY;

struct Scratch {
  fs::path dir;
  explicit Scratch(const std::string& name)
      : dir(fs::temp_directory_path() /
            ("efgsim-paths-" + name + "-" + std::to_string(::getpid()))) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() { fs::remove_all(dir); }
};

void fifo(const fs::path& p) {
  ASSERT_EQ(::mkfifo(p.c_str(), 0644), 0) << p;
}
// A character device with /dev/null's numbers (writing to it is harmless), in a scratch dir.
void device(const fs::path& p) {
  ASSERT_EQ(::mknod(p.c_str(), S_IFCHR | 0600, makedev(1, 3)), 0) << p;
}
void text(const fs::path& p, const std::string& s) {
  std::ofstream(p) << s;
}
std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}
mode_t type(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 ? (st.st_mode & S_IFMT) : 0;
}

// The message of the OutputError that f throws ("" if none).
template <class F>
std::string refusal(F f) {
  try {
    f();
  } catch (const OutputError& e) {
    return e.what();
  }
  return "";
}

Ended runEfgsim(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv{kBinary};
  argv.insert(argv.end(), args.begin(), args.end());
  return efgsim::test::wait(efgsim::test::start(argv, log));
}

std::string scene(const std::string& name) {
  return efgsim::test::scenepath(name);
}

// Names in dir that start with '.' (temporaries) and any file "PWNED" (a command that ran).
std::vector<std::string> strays(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n[0] == '.' || n == "PWNED") out.push_back(e.path().string());
  }
  return out;
}

}  // namespace

// --- The rule ---------------------------------------------------------------------------

TEST(OutputPath, AbsentOrRegularFileIsWrittenWhereNamed) {
  Scratch s("plain");
  EXPECT_EQ(efgsim::io::outputTarget(s.dir / "new.png"), s.dir / "new.png");
  text(s.dir / "old.png", "x");
  EXPECT_EQ(efgsim::io::outputTarget(s.dir / "old.png"), s.dir / "old.png");
}

TEST(OutputPath, SymlinkIsFollowedToItsFinalTarget) {
  Scratch s("links");
  fs::create_directories(s.dir / "sub");
  text(s.dir / "sub" / "real.csv", "x");
  fs::create_symlink("sub/real.csv", s.dir / "rel");   // relative to the link's directory
  fs::create_symlink(s.dir / "rel", s.dir / "chain");  // a chain, absolute
  fs::create_symlink("sub/absent.csv", s.dir / "dangling");
  EXPECT_EQ(efgsim::io::outputTarget(s.dir / "rel"), s.dir / "sub/real.csv");
  EXPECT_EQ(efgsim::io::outputTarget(s.dir / "chain"), s.dir / "sub/real.csv");
  EXPECT_EQ(efgsim::io::outputTarget(s.dir / "dangling"), s.dir / "sub/absent.csv");
  // The temporary goes next to the target, so that the rename stays in one directory.
  const efgsim::io::TempFile t = efgsim::io::createTemporary(s.dir / "sub/real.csv", "tmp");
  ::close(t.fd);
  EXPECT_EQ(t.path.parent_path(), s.dir / "sub");
  efgsim::io::commitTemporary(t.path, s.dir / "sub/real.csv");
  EXPECT_EQ(read(s.dir / "sub/real.csv"), "");
  EXPECT_EQ(type(s.dir / "rel"), S_IFLNK);
}

TEST(OutputPath, SpecialFilesAreRefusedWithTheirNames) {
  Scratch s("special");
  fifo(s.dir / "f");
  device(s.dir / "null");
  fs::create_directories(s.dir / "d");
  fs::create_symlink("f", s.dir / "to-fifo");
  fs::create_symlink(s.dir / "null", s.dir / "to-device");
  const struct {
    const char* name;
    const char* says;
  } cases[] = {{"f", "a FIFO"},
               {"null", "a character device"},
               {"d", "a directory"},
               {"to-fifo", "a FIFO"},
               {"to-device", "a character device"}};
  for (const auto& c : cases) {
    const std::string why = refusal([&] { efgsim::io::outputTarget(s.dir / c.name); });
    EXPECT_TRUE(has(why, (s.dir / c.name).string()) && has(why, c.says)) << c.name << ": " << why;
  }
  EXPECT_TRUE(has(refusal([&] { efgsim::io::outputTarget(s.dir / "to-fifo"); }), "a symlink to"));
  EXPECT_EQ(type(s.dir / "f"), S_IFIFO);
  EXPECT_EQ(type(s.dir / "null"), S_IFCHR);
}

TEST(OutputPath, NamesThatCannotBeAFileAreRefused) {
  Scratch s("names");
  text(s.dir / "file", "x");
  fs::create_symlink("loop2", s.dir / "loop1");
  fs::create_symlink("loop1", s.dir / "loop2");
  const std::vector<std::pair<fs::path, std::string>> cases{
      {s.dir / "missing" / "x.png", "does not exist"},
      {s.dir / "file" / "x.png", "Not a directory"},
      {s.dir / "x.png" / "", "names no file"},
      {s.dir / std::string(NAME_MAX + 1, 'n'), "File name too long"},
      {s.dir / "loop1", "Too many levels of symbolic links"},
      {"", "empty"}};
  for (const auto& c : cases) {  // not a structured binding: clang 14 cannot capture one
    const fs::path& p = c.first;
    const std::string why = refusal([&] { efgsim::io::outputTarget(p); });
    EXPECT_TRUE(has(why, c.second)) << p << ": " << why;
  }
}

TEST(OutputPath, TemporaryOfALongestNameFitsItsDirectory) {
  Scratch s("long");
  const fs::path target = s.dir / std::string(NAME_MAX, 'n');
  const efgsim::io::TempFile t = efgsim::io::createTemporary(target, "partial.mp4");
  ASSERT_GE(t.fd, 0);
  ::close(t.fd);
  EXPECT_LE(t.path.filename().string().size(), static_cast<std::size_t>(NAME_MAX));
  EXPECT_EQ(t.path.filename().string()[0], '.');
  efgsim::io::commitTemporary(t.path, target);
  EXPECT_EQ(type(target), S_IFREG);
}

// The check right before the rename: a FIFO put in place after the first check is kept, and
// the temporary is removed.
TEST(OutputPath, TargetTurnedSpecialBeforeTheRenameIsKept) {
  Scratch s("late");
  const fs::path target = efgsim::io::outputTarget(s.dir / "out.json");
  const efgsim::io::TempFile t = efgsim::io::createTemporary(target, "tmp");
  ::close(t.fd);
  fifo(target);
  EXPECT_TRUE(has(refusal([&] { efgsim::io::commitTemporary(t.path, target); }), "a FIFO"));
  EXPECT_EQ(type(target), S_IFIFO);
  EXPECT_FALSE(fs::exists(t.path));
}

TEST(OutputPath, OutputDirectoryIsADirectoryOrASymlinkToOne) {
  Scratch s("dirs");
  fs::create_directories(s.dir / "real");
  fs::create_symlink("real", s.dir / "to-dir");
  fs::create_symlink("made/here", s.dir / "dangling");
  text(s.dir / "file", "x");
  fs::create_symlink("file", s.dir / "to-file");
  fifo(s.dir / "f");
  EXPECT_FALSE(efgsim::io::prepareDirectory(s.dir / "to-dir"));
  EXPECT_TRUE(efgsim::io::prepareDirectory(s.dir / "dangling"));
  EXPECT_TRUE(fs::is_directory(s.dir / "made/here"));
  EXPECT_EQ(type(s.dir / "dangling"), S_IFLNK);
  for (const char* bad : {"file", "to-file", "f"}) {
    const std::string why = refusal([&] { efgsim::io::prepareDirectory(s.dir / bad); });
    EXPECT_TRUE(has(why, (s.dir / bad).string()) && has(why, "not a directory")) << why;
  }
  EXPECT_TRUE(has(refusal([&] { efgsim::io::prepareDirectory(s.dir / "file"); }), "is a file"));
  EXPECT_EQ(read(s.dir / "file"), "x");
  EXPECT_EQ(type(s.dir / "f"), S_IFIFO);
  EXPECT_TRUE(strays(s.dir).empty()) << strays(s.dir).front();  // no probe file left
}

// A run that fails removes the output directory it made: through a symlink, the directory
// it made (the link was there before and stays).
TEST(OutputPath, EmptyDirectoryMadeThroughASymlinkIsRemovedAgain) {
  Scratch s("remove");
  fs::create_symlink("made", s.dir / "link");
  ASSERT_TRUE(efgsim::prepareOutputDir(s.dir / "link"));
  efgsim::removeIfEmpty(s.dir / "link");
  EXPECT_FALSE(fs::exists(s.dir / "made"));
  EXPECT_EQ(type(s.dir / "link"), S_IFLNK);
}

// --- Every command that writes ------------------------------------------------------------

// The movie's name reaches ffmpeg as one argument: quotes, $(...), backticks and newlines are
// part of the file name, nothing runs, and the movie plays (ffprobe counts its frames).
TEST(OutputPaths, MovieNameIsNeverReadByAShell) {
  Scratch s("movie");
  const std::string pwn = (s.dir / "PWNED").string();
  fs::create_directories(s.dir / "bob's");
  for (const fs::path& movie : {s.dir / ("y'$(touch " + pwn + ")'.mp4"), s.dir / "bob's" / "y.mp4",
                                s.dir / ("a`touch " + pwn + "`; b\n\"c\".mp4")}) {
    const Ended e = runEfgsim({"render", scene("flying_spaghetti.toml"), "--set",
                               "solver.t_end=0.1", "--size", "64x64", "-o", movie.string()},
                              s.dir / "log");
    EXPECT_TRUE(e.exited && e.status == 0) << movie << ": " << e.output;
    const Ended probe = efgsim::test::wait(
        efgsim::test::start({"/usr/bin/ffprobe", "-v", "error", "-select_streams", "v:0",
                             "-count_frames", "-show_entries", "stream=width,height,nb_read_frames",
                             "-of", "csv=p=0", "file:" + movie.string()},
                            s.dir / "probe"));
    EXPECT_EQ(probe.output, "64,64,4\n") << movie;  // t = 0, 1/30, 2/30, 3/30
  }
  EXPECT_TRUE(strays(s.dir).empty()) << strays(s.dir).front();
}

// A FIFO, a device or a directory where a command would write: status 1, the path named, the
// file kept as it was, and no temporary left.
TEST(OutputPaths, EveryWriterRefusesASpecialFileAndKeepsIt) {
  Scratch s("refuse");
  const fs::path d = s.dir;
  for (const char* sub : {"run", "static", "png", "at", "study", "plan"})
    fs::create_directories(d / sub);
  fifo(d / "run" / "history.csv");
  device(d / "static" / "summary.json");
  fifo(d / "movie.mp4");
  fifo(d / "png" / "frame_000000.png");
  fs::create_directories(d / "at" / "t_0.05.png");
  fifo(d / "study" / "study.csv");
  fifo(d / "plan" / "study.json");
  fifo(d / "save.json");
  device(d / "snap.png");
  text(d / "inspect",
       "save " + (d / "save.json").string() + "\nsnap " + (d / "snap.png").string() + "\n");
  const std::string spaghetti = scene("flying_spaghetti.toml"),
                    joint = scene("translational_joint.toml");
  struct Case {
    std::vector<std::string> args;
    fs::path kept;
    int status;
  };
  // compare reports any error as 2 (0 same, 1 different).
  const std::vector<Case> cases{
      {{"run", spaghetti, "--set", "solver.t_end=0.05", "--out", (d / "run").string()},
       d / "run/history.csv",
       1},
      {{"run", scene("cantilever.toml"), "--out", (d / "static").string()},
       d / "static/summary.json",
       1},
      {{"render", spaghetti, "--set", "solver.t_end=0.05", "--size", "64x64", "-o",
        (d / "movie.mp4").string()},
       d / "movie.mp4",
       1},
      {{"render", spaghetti, "--set", "solver.t_end=0.05", "--size", "64x64", "--png", "-o",
        (d / "png").string()},
       d / "png/frame_000000.png",
       1},
      {{"render", spaghetti, "--set", "solver.t_end=0.05", "--size", "64x64", "--at", "0.05", "-o",
        (d / "at").string()},
       d / "at/t_0.05.png",
       1},
      {{"inspect", joint, "--script", (d / "inspect").string()}, d / "save.json", 1},
      {{"study", scene("cantilever.toml"), "--vary", "beam.cantilever.discretization.nodes=11,21",
        "--metric", "cantilever.end.v", "--no-plots", "-o", (d / "study").string()},
       d / "study/study.csv",
       1},
      {{"study", scene("cantilever.toml"), "--vary", "beam.cantilever.discretization.nodes=11,21",
        "--metric", "cantilever.end.v", "-o", (d / "plan").string()},
       d / "plan/study.json",
       1},
  };
  for (const auto& c : cases) {
    const mode_t before = type(c.kept);
    const Ended e = runEfgsim(c.args, d / "log");
    EXPECT_TRUE(e.exited && e.status == c.status) << c.args[0] << ": " << e.output;
    EXPECT_TRUE(has(e.output, c.kept.string())) << e.output;
    EXPECT_EQ(type(c.kept), before) << c.kept;
  }
  // snap (the script stopped at save, which was refused): alone.
  text(d / "inspect", "snap " + (d / "snap.png").string() + " --size 64x64\n");
  const Ended e = runEfgsim({"inspect", joint, "--script", (d / "inspect").string()}, d / "log");
  EXPECT_TRUE(e.exited && e.status == 1 && has(e.output, "a character device")) << e.output;
  EXPECT_EQ(type(d / "snap.png"), S_IFCHR);
  EXPECT_TRUE(strays(d).empty()) << strays(d).front();
}

// A symlink where a command writes: the file it points to is written, the link stays.
TEST(OutputPaths, EveryWriterWritesASymlinksTarget) {
  Scratch s("follow");
  const fs::path d = s.dir, t = d / "targets";
  for (const char* sub : {"targets", "run", "png", "diff"}) fs::create_directories(d / sub);
  const std::vector<std::pair<fs::path, std::string>> links{
      {d / "run" / "history.csv", "history.csv"},
      {d / "run" / "summary.json", "summary.json"},
      {d / "movie.mp4", "movie.mp4"},
      {d / "png" / "frame_000000.png", "frame.png"},
      {d / "save.json", "save.json"},
      {d / "snap.png", "snap.png"},
      {d / "diff" / "frame_000000.png", "diff.png"}};
  for (const auto& [link, target] : links) {
    text(t / target, "old");
    fs::create_symlink(fs::relative(t / target, link.parent_path()), link);
  }
  const std::string spaghetti = scene("flying_spaghetti.toml");
  text(d / "inspect", "save " + (d / "save.json").string() + "\nsnap " + (d / "snap.png").string() +
                          " --size 64x64\n");
  const std::vector<std::vector<std::string>> commands{
      {"run", spaghetti, "--set", "solver.t_end=0.05", "--out", (d / "run").string()},
      {"render", spaghetti, "--set", "solver.t_end=0.05", "--size", "64x64", "-o",
       (d / "movie.mp4").string()},
      {"render", spaghetti, "--set", "solver.t_end=0.05", "--size", "64x64", "--png", "-o",
       (d / "png").string()},
      {"render", spaghetti, "--set", "solver.t_end=0.05", "--size", "64x64", "--png", "-o",
       (d / "ref").string()},
      {"inspect", scene("translational_joint.toml"), "--script", (d / "inspect").string()},
  };
  for (const auto& c : commands) {
    const Ended e = runEfgsim(c, d / "log");
    EXPECT_TRUE(e.exited && e.status == 0) << c[0] << ": " << e.output;
  }
  const Ended e = runEfgsim(
      {"compare", (d / "ref").string(), (d / "png").string(), "--diff", (d / "diff").string()},
      d / "log");
  EXPECT_TRUE(e.exited && e.status <= 1) << e.output;
  for (const auto& [link, target] : links) {
    EXPECT_EQ(type(link), S_IFLNK) << link;
    EXPECT_EQ(type(t / target), S_IFREG) << target;
    EXPECT_GT(fs::file_size(t / target), 3u) << target << " was not written";
  }
  EXPECT_TRUE(strays(d).empty()) << strays(d).front();
}

// The output directory of run and render: a symlink to a directory is used, a file or FIFO is
// refused before anything is simulated.
TEST(OutputPaths, OutputDirectoryThatIsNoDirectoryIsRefused) {
  Scratch s("outdir");
  const fs::path d = s.dir;
  fs::create_directories(d / "real");
  fs::create_symlink("real", d / "to-dir");
  fifo(d / "f");
  text(d / "file", "x");
  const std::string spaghetti = scene("flying_spaghetti.toml");
  Ended e =
      runEfgsim({"run", spaghetti, "--set", "solver.t_end=0.05", "--out", (d / "to-dir").string()},
                d / "log");
  EXPECT_TRUE(e.exited && e.status == 0) << e.output;
  EXPECT_TRUE(fs::is_regular_file(d / "real" / "history.csv"));
  for (const char* bad : {"f", "file"})
    for (const std::string cmd : {"run", "render"}) {
      std::vector<std::string> args{cmd, spaghetti, "--set", "solver.t_end=0.05", "--png", "-o"};
      if (cmd == "run") args.erase(args.end() - 2, args.end()), args.push_back("--out");
      args.push_back((d / bad).string());
      e = runEfgsim(args, d / "log");
      EXPECT_TRUE(e.exited && e.status == 1) << cmd << " " << bad << ": " << e.output;
      EXPECT_TRUE(has(e.output, (d / bad).string()) && has(e.output, "not a directory"))
          << e.output;
      EXPECT_FALSE(has(e.output, "steps")) << "simulated before checking the output:\n" << e.output;
    }
  // compare --diff: the same rule (an output error, status 1), not an uncaught exception.
  e = runEfgsim(
      {"render", spaghetti, "--at", "0.05", "--size", "64x64", "-o", (d / "ref").string()},
      d / "log");
  ASSERT_TRUE(e.exited && e.status == 0) << e.output;
  for (const char* bad : {"f", "file"}) {
    e = runEfgsim(
        {"compare", (d / "ref").string(), (d / "ref").string(), "--diff", (d / bad).string()},
        d / "log");
    EXPECT_TRUE(e.exited && e.status == 1) << "compare --diff " << bad << ": " << e.output;
    EXPECT_TRUE(has(e.output, (d / bad).string()) && has(e.output, "not a directory")) << e.output;
  }
  EXPECT_EQ(type(d / "f"), S_IFIFO);
  EXPECT_EQ(read(d / "file"), "x");
}

// A size the renderer cannot make is bad input (status 2, the option named), found before the
// simulation: too small, too large, and odd for an MP4 (yuv420p halves both axes).
TEST(OutputPaths, RenderSizeIsCheckedBeforeRendering) {
  Scratch s("size");
  for (const std::string size : {"15x16", "16x9000", "161x90", "160x91"}) {
    const Ended e =
        runEfgsim({"render", scene("flying_spaghetti.toml"), "--set", "solver.t_end=0.05", "--size",
                   size, "-o", (s.dir / "m.mp4").string()},
                  s.dir / "log");
    EXPECT_TRUE(e.exited && e.status == 2) << size << ": " << e.output;
    EXPECT_TRUE(has(e.output, "--size " + size)) << e.output;
    EXPECT_FALSE(has(e.output, "frames")) << e.output;
  }
  // An odd size is fine for PNG frames.
  const Ended e = runEfgsim({"render", scene("flying_spaghetti.toml"), "--set", "solver.t_end=0.05",
                             "--size", "65x33", "--png", "-o", (s.dir / "png").string()},
                            s.dir / "log");
  EXPECT_TRUE(e.exited && e.status == 0) << e.output;
}

// snap to a directory says what is wrong (not "Success"); `snap --size` is a usage error, not
// a file named "--size".
TEST(OutputPaths, SnapNeedsAFileName) {
  Scratch s("snap");
  const fs::path cwd = fs::current_path();
  fs::current_path(s.dir);  // where a file named "--size" would appear
  text(s.dir / "dir.inspect", "snap " + s.dir.string() + "\n");
  Ended e = runEfgsim({"inspect", scene("translational_joint.toml"), "--script", "dir.inspect"},
                      s.dir / "log");
  EXPECT_TRUE(e.exited && e.status == 1) << e.output;
  EXPECT_TRUE(has(e.output, "is a directory") && !has(e.output, "Success")) << e.output;
  for (const char* line : {"snap --size\n", "snap --size 64x64\n", "save -x\n"}) {
    text(s.dir / "opt.inspect", line);
    e = runEfgsim({"inspect", scene("translational_joint.toml"), "--script", "opt.inspect"},
                  s.dir / "log");
    EXPECT_TRUE(e.exited && e.status == 2) << line << e.output;
    EXPECT_TRUE(has(e.output, "opt.inspect:1:")) << e.output;
  }
  fs::current_path(cwd);
  EXPECT_FALSE(fs::exists(s.dir / "--size"));
  EXPECT_FALSE(fs::exists(s.dir / "-x"));
}

// study's charts: neither the output directory's name nor a text of the plan (a setting's path
// in a hand-edited study.json, shown in the titles) is read as gnuplot commands (gnuplot's
// system() runs a shell).
TEST(OutputPaths, StudyChartsReadNoNameAsGnuplotCommands) {
  Scratch s("gnuplot");
  const fs::path d = s.dir / "s'; system('touch PWNED'); '";
  Ended e = runEfgsim(
      {"study", scene("cantilever.toml"), "--vary", "beam.cantilever.discretization.nodes=11,21",
       "--metric", "cantilever.end.v", "-o", d.string()},
      s.dir / "log");
  ASSERT_TRUE(e.exited && e.status == 0) << e.output;
  int charts = 0;
  for (const auto& f : fs::directory_iterator(d))
    charts +=
        f.path().extension() == ".png" && f.path().filename().string().rfind("pareto_", 0) == 0;
  EXPECT_EQ(charts, 1) << "the Pareto chart, written through the quoted directory name";
  std::string plan = read(d / "study.json");
  const std::string path = "beam.cantilever.discretization.nodes";
  // In JSON: path"; system("touch DIR/PWNED"); print "   (valid gnuplot if pasted into a title)
  const std::string pwn = (s.dir / "PWNED").string();
  plan.replace(plan.find(path), path.size(),
               path + "\\\"; system(\\\"touch " + pwn + "\\\"); print \\\"");
  text(d / "study.json", plan);
  // Such a path is no scene key: collect refuses the plan (and its cases' results, whose sets
  // differ) before any chart is drawn; nothing is run either way.
  e = runEfgsim({"study", "--collect", d.string()}, s.dir / "log");
  EXPECT_TRUE(e.exited && e.status == 2) << e.output;
  EXPECT_FALSE(fs::exists(pwn));
  EXPECT_TRUE(strays(s.dir).empty()) << strays(s.dir).front();
}
