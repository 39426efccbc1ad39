# cmake -DOUT=page_files.cpp -DDIR=tools/view/page -P embed_page.cmake: compiles the page's
# files into efgsim (efgsim view serves only these, never a file from the disk). Every byte is
# written as a \xHH escape, so no file content can end the string literal.
set(out "// Generated from tools/view/page/ by tools/view/embed_page.cmake: do not edit.\n")
string(APPEND out "#include \"tools/view/view_routes.hpp\"\n\nnamespace efgsim {\nnamespace {\n\n")
set(table "")
function(embed name path type)
  file(READ "${DIR}/${name}" hex HEX)
  string(LENGTH "${hex}" n)
  math(EXPR bytes "${n} / 2")
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "\\\\x\\1" escaped "${hex}")
  string(MAKE_C_IDENTIFIER "${name}" id)
  set(out "${out}const char k_${id}[] = \"${escaped}\";\n" PARENT_SCOPE)
  set(table "${table}      {\"${path}\", \"${type}; charset=utf-8\", std::string_view(k_${id}, ${bytes})},\n"
      PARENT_SCOPE)
endfunction()
embed(index.html "/" text/html)
embed(view.js "/view.js" text/javascript)
embed(view.css "/view.css" text/css)
string(APPEND out "\n}  // namespace\n\nconst std::vector<PageFile>& pageFiles() {\n")
string(APPEND out "  static const std::vector<PageFile> files = {\n${table}  };\n  return files;\n}\n\n")
string(APPEND out "}  // namespace efgsim\n")
file(WRITE "${OUT}.tmp" "${out}")
file(RENAME "${OUT}.tmp" "${OUT}")
