#include "tests/fault_support.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <sstream>
#include <sys/mount.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace efgsim::test {

fs::path freshDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("efgsim-fault-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

std::vector<std::string> leftovers(const fs::path& dir, bool below) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  auto note = [&](const fs::directory_entry& e) {
    if (e.path().filename().string()[0] == '.') out.push_back(fs::relative(e.path(), dir).string());
  };
  if (below)
    for (const auto& e : fs::recursive_directory_iterator(dir)) note(e);
  else
    for (const auto& e : fs::directory_iterator(dir)) note(e);
  return out;
}

std::vector<std::string> filesIn(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

History readHistory(const fs::path& p) {
  History h;
  std::ifstream in(p, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.empty() || bytes.back() != '\n') {
    h.problem = "does not end with a complete line";
    return h;
  }
  std::istringstream lines(bytes);
  std::string line;
  std::getline(lines, line);
  h.columns = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
  while (std::getline(lines, line)) {
    std::istringstream cells(line);
    std::size_t n = 0;
    double t = 0.0;
    for (std::string c; std::getline(cells, c, ','); ++n) {
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      if (c.empty() || *end != '\0')
        h.problem = "row " + std::to_string(h.t.size()) + ": '" + c + "'";
      if (n == 0) t = v;
    }
    if (n != h.columns)
      h.problem = "row " + std::to_string(h.t.size()) + " has " + std::to_string(n) + " fields";
    h.t.push_back(t);
  }
  return h;
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

SmallTmpfs::SmallTmpfs(const fs::path& d, const std::string& size) : dir(d) {
  fs::create_directories(dir);
  mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, ("size=" + size).c_str()) == 0;
}

SmallTmpfs::~SmallTmpfs() {
  if (mounted) ::umount(dir.c_str());
  fs::remove_all(dir);
}

}  // namespace efgsim::test
