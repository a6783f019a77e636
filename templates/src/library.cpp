// The template library on disk: templates/data/*.tmpl, read once.
#include "hexdual/templates/library.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "hexdual/core/error.hpp"

#ifndef HEXDUAL_TEMPLATE_DIR
#define HEXDUAL_TEMPLATE_DIR "templates/data"
#endif

namespace hexdual::templates {

std::string template_dir() {
  if (const char* env = std::getenv("HEXDUAL_TEMPLATE_DIR"); env && *env) return env;
  return HEXDUAL_TEMPLATE_DIR;
}

std::vector<Template> load_library(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(dir + ": template directory not found (set HEXDUAL_TEMPLATE_DIR)");
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().extension() == ".tmpl") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  std::vector<Template> out;
  for (const auto& f : files) {
    Template t = load_template(f);
    for (const Template& o : out)
      if (o.name == t.name) throw Error(f + ": template name '" + t.name + "' is used twice in " + dir);
    out.push_back(std::move(t));
  }
  return out;
}

std::span<const Template> default_library() {
  static std::once_flag once;
  static std::vector<Template> lib;
  std::call_once(once, [] { lib = load_library(template_dir()); });
  return lib;
}

const Template* find_template(std::span<const Template> library, const std::string& name) {
  for (const Template& t : library)
    if (t.name == name) return &t;
  return nullptr;
}

const Template* find_template_for(std::span<const Template> library, SplitPattern target, const std::string& family) {
  const EdgeMask c = canonical(target.mask);
  for (const Template& t : library)
    if (t.family == family && canonical(t.pattern.mask) == c) return &t;
  return nullptr;
}

}  // namespace hexdual::templates
