#include "cli.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace hexdual::cli {

std::vector<Command>& commands() {
  static std::vector<Command> registry;
  return registry;
}

Args::Args(int argc, char** argv, const std::vector<std::string>& flags) {
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a.size() > 2 && a.rfind("--", 0) == 0) {
      std::string key = a.substr(2), val;
      const auto eq = key.find('=');
      if (eq != std::string::npos) {
        val = key.substr(eq + 1);
        key = key.substr(0, eq);
      } else if (key != "help" && key != "json" && std::find(flags.begin(), flags.end(), key) == flags.end()) {
        if (i + 1 >= argc) throw UsageError("option --" + key + " needs a value");
        val = argv[++i];
      }
      options_.emplace(key, val);
    } else if (a == "-o") {
      if (i + 1 >= argc) throw UsageError("option -o needs a value");
      options_.emplace("o", argv[++i]);
    } else if (a == "-h") {
      options_.emplace("help", "");
    } else {
      positional_.push_back(a);
    }
  }
}

std::optional<std::string> Args::get(const std::string& key) const {
  const auto n = options_.count(key);
  if (n == 0) return std::nullopt;
  if (n > 1) throw UsageError("option --" + key + " given more than once");
  return options_.find(key)->second;
}

std::string Args::require(const std::string& key) const {
  auto v = get(key);
  if (!v) throw UsageError(key == "o" ? "missing output file (-o OUT)" : "missing option --" + key);
  if (key == "o" && v->empty()) throw UsageError("-o: the output file name is empty");
  return *v;
}

std::vector<std::string> Args::all(const std::string& key) const {
  std::vector<std::string> out;
  auto [lo, hi] = options_.equal_range(key);
  for (auto it = lo; it != hi; ++it) out.push_back(it->second);
  return out;
}

void Args::allow(const std::vector<std::string>& known) const {
  for (const auto& [k, v] : options_) {
    if (k == "help" || k == "json") continue;
    if (std::find(known.begin(), known.end(), k) == known.end())
      throw UsageError("unknown option " + (k == "o" ? std::string("-o") : "--" + escape_text(k)));
  }
}

std::vector<long> parse_dims(const std::string& text, std::size_t count, const std::string& what) {
  std::vector<long> out;
  std::string cur;
  auto flush = [&] {
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(cur.c_str(), &end, 10);
    if (cur.empty() || *end != '\0' || v < 1)
      throw UsageError(what + ": " + quote(text) + " is not " + std::to_string(count) + " positive integers like 4x4x4");
    if (v > 2147483647 || errno == ERANGE)  // never wrapped: 4294967297 is not 1
      throw UsageError(what + ": " + quote(cur) + " is too large (at most 2147483647)");
    out.push_back(v);
    cur.clear();
  };
  for (char c : text) {
    if (c == 'x' || c == 'X' || c == ',') flush();
    else cur += c;
  }
  flush();
  if (out.size() != count)
    throw UsageError(what + ": " + quote(text) + " is not " + std::to_string(count) + " positive integers like 4x4x4");
  return out;
}

std::vector<double> parse_numbers(const std::string& text, const std::string& what) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v)) throw UsageError(what + ": " + quote(item) + " is not a finite number");
    out.push_back(v);
  }
  return out;
}

void Json::sep() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (!first_.back()) out_ += ',';
  first_.back() = false;
}
Json& Json::begin_object() { sep(); out_ += '{'; first_.push_back(true); return *this; }
Json& Json::end_object() { out_ += '}'; first_.pop_back(); return *this; }
Json& Json::begin_array() { sep(); out_ += '['; first_.push_back(true); return *this; }
Json& Json::end_array() { out_ += ']'; first_.pop_back(); return *this; }
Json& Json::key(const std::string& k) {
  sep();
  write_string(k);
  out_ += ':';
  after_key_ = true;
  return *this;
}
Json& Json::value(const std::string& s) {
  sep();
  write_string(s);
  return *this;
}
void Json::write_string(const std::string& s) {
  out_ += '"';
  for (char c : s) {
    switch (c) {
      case '"': out_ += "\\\""; break;
      case '\\': out_ += "\\\\"; break;
      case '\n': out_ += "\\n"; break;
      case '\t': out_ += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
          out_ += buf;
        } else {
          out_ += c;
        }
    }
  }
  out_ += '"';
}
std::string json_real(double d) {
  if (!std::isfinite(d)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", d);
  return buf;
}
Json& Json::value(double d) {
  sep();
  out_ += json_real(d);
  return *this;
}
Json& Json::value(long long i) { sep(); out_ += std::to_string(i); return *this; }
Json& Json::value(bool b) { sep(); out_ += b ? "true" : "false"; return *this; }
Json& Json::null() { sep(); out_ += "null"; return *this; }

int print_help(const std::string& text) {
  std::cout << text;
  if (!text.empty() && text.back() != '\n') std::cout << '\n';
  return 0;
}

}  // namespace hexdual::cli
