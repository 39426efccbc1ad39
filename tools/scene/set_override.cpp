#include "tools/scene/set_override.hpp"

#include <cstdlib>
#include <cctype>
#include <charconv>
#include <vector>

#include "tools/scene/toml_guard.hpp"

namespace efgsim {
namespace {

std::vector<std::string> splitPath(const std::string& path) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (true) {
    const std::size_t dot = path.find('.', pos);
    out.push_back(path.substr(pos, dot - pos));
    if (dot == std::string::npos) break;
    pos = dot + 1;
  }
  return out;
}

bool isArrayOfTables(const toml::node* n) {
  const toml::array* a = n ? n->as_array() : nullptr;
  return a && !a->empty() && a->is_array_of_tables();
}

}  // namespace

std::string entryName(const toml::table& entry, std::size_t index) {
  if (auto n = entry.get_as<std::string>("name"); n && !n->get().empty()) return n->get();
  return std::to_string(index);
}

void applyOverride(toml::table& root, const std::string& assignment, SourceContext& ctx) {
  const std::string where = "--set " + assignment;
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError(where, "", "expected PATH=VALUE, e.g. solver.dt=5e-4");
  const std::string path = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  const std::vector<std::string> segs = splitPath(path);
  for (const auto& s : segs)
    if (s.empty()) throw SceneError(where, path, "empty segment in the key path");

  toml::table* cur = &root;
  std::string norm, normIdx;  // the key path with entries by name, and by index
  auto join = [&](const std::string& s) {
    norm = norm.empty() ? s : norm + "." + s;
    normIdx = normIdx.empty() ? s : normIdx + "." + s;
  };
  for (std::size_t i = 0; i + 1 < segs.size(); ++i) {
    toml::node* child = cur->get(segs[i]);
    if (isArrayOfTables(child)) {
      // The next segment picks the entry by name or by index.
      toml::array& arr = *child->as_array();
      const std::string& sel = segs[++i];
      toml::table* found = nullptr;
      std::string names;
      for (std::size_t k = 0; k < arr.size(); ++k) {
        toml::table& e = *arr.get(k)->as_table();
        const std::string nm = entryName(e, k);
        names += (names.empty() ? "" : ", ") + nm;
        std::size_t idx = 0;
        const auto [p, ec] = std::from_chars(sel.data(), sel.data() + sel.size(), idx);
        if (nm == sel || (ec == std::errc() && p == sel.data() + sel.size() && idx == k)) {
          found = &e;
          join(segs[i - 1]);
          norm += "." + nm;
          normIdx += "." + std::to_string(k);
          break;
        }
      }
      if (!found)
        throw SceneError(where, path,
                         "no [[" + segs[i - 1] + "]] entry named '" + sel + "' (there are: " +
                             names + ")");
      if (i + 1 == segs.size())
        throw SceneError(where, path, "a whole [[" + segs[i - 1] + "]] entry cannot be set");
      cur = found;
      continue;
    }
    if (child && !child->is_table())
      throw SceneError(where, path, "'" + (norm.empty() ? segs[i] : norm + "." + segs[i]) +
                                        "' is a value, not a table");
    if (!child) {
      if (segs[i] == "beam" || segs[i] == "support" || segs[i] == "load" || segs[i] == "joint")
        throw SceneError(where, path, "the scene has no [[" + segs[i] + "]] entries");
      child = cur->insert_or_assign(segs[i], toml::table{}).first->second.as_table();
      ctx.overrides[norm.empty() ? segs[i] : norm + "." + segs[i]] = where;  // made by the --set
      ctx.overrides[normIdx.empty() ? segs[i] : normIdx + "." + segs[i]] = where;
    }
    join(segs[i]);
    cur = child->as_table();
  }
  const std::string& last = segs.back();
  if (isArrayOfTables(cur->get(last)) || (cur->get(last) && cur->get(last)->is_table()))
    throw SceneError(where, path, "'" + last + "' is a table; set one of its keys");
  join(last);
  // Read VALUE as TOML; a bare word (fem, penalty) is taken as a string. Something that looks
  // like a number, array, table or quoted string but does not parse is an error, not a string.
  // (A non-ASCII character outside a string is not TOML, and toml++ must not see it:
  // tools/scene/toml_guard.hpp.)
  std::string notToml;
  if (nonAsciiOutsideStrings(value)) {
    notToml = "a non-ASCII character outside a string";
  } else {
    try {
      toml::table parsed = toml::parse("v = " + value, std::string_view(where));
      cur->insert_or_assign(last, *parsed.get("v"));
    } catch (const toml::parse_error& e) {
      notToml = std::string(e.description());
    }
  }
  if (!notToml.empty()) {
    const bool bareWord = !value.empty() && value.find_first_of("[]{}\"'=,#") == std::string::npos &&
                          !(std::isdigit(static_cast<unsigned char>(value[0])) || value[0] == '-' ||
                            value[0] == '+' || value[0] == '.');
    // "2.5h" (a support radius in node spacings) is a string too.
    char* end = nullptr;
    const std::string num = value.size() > 1 && value.back() == 'h' ? value.substr(0, value.size() - 1) : "";
    const bool spacings = !num.empty() && (std::strtod(num.c_str(), &end), end == num.c_str() + num.size());
    if (!bareWord && !spacings)
      throw SceneError(where, path, "the value is not valid TOML: " + notToml);
    cur->insert_or_assign(last, value);
  }
  ctx.overrides[norm] = where;
  ctx.overrides[normIdx] = where;
  // A renamed entry is addressed by its new name from here on.
  if (last == "name" && segs.size() >= 3) {
    const auto* nv = cur->get_as<std::string>("name");
    const std::string parent = norm.substr(0, norm.rfind('.'));
    const std::string arrayKey = parent.substr(0, parent.rfind('.'));
    if (nv) ctx.overrides[arrayKey + "." + nv->get()] = where;
  }
}

}  // namespace efgsim
