#include "ramppi/config_overrides.hpp"

#include <fmt/format.h>

#include <unistd.h>
#include <cerrno>
#include <cstring>

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>

#include "ramppi/config.hpp"
#include "ramppi/config_reader.hpp"
#include "ramppi/error.hpp"

namespace fs = std::filesystem;

namespace ramppi {
namespace detail {

namespace {

// The array index a path part names, when it is one below `size` (digits only; a number too
// large for size_t is no index either, not an exception).
std::optional<size_t> array_index(const std::string& s, size_t size) {
  if (s.empty() || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return std::nullopt;
  size_t v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || v >= size) return std::nullopt;
  return v;
}

std::string index_range(size_t size) {
  return size == 0 ? std::string("the array is empty") : fmt::format("0..{}", size - 1);
}

}  // namespace

Override make_override(std::string path, const toml::node& value) {
  Override o;
  o.path = std::move(path);
  o.holder.insert_or_assign("v", value);
  o.source = value.source();  // the copy in holder does not keep it
  return o;
}

Override parse_override(const std::string& key_value) {
  const auto eq = key_value.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(
        fmt::format("--set {}: write key=value (e.g. controller.backend=cuda)", key_value));
  const std::string key = key_value.substr(0, eq), text = key_value.substr(eq + 1);
  toml::table holder;
  try {
    holder = toml::parse(fmt::format("v = {}", text));
  } catch (const toml::parse_error&) {
    holder.insert_or_assign("v", text);  // a bare word: a string
  }
  Override o = make_override(key, *holder.get("v"));
  o.source = {};  // not from a file: errors name the --set
  return o;
}

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : path) {
    if (c == '.') parts.push_back(cur), cur.clear();
    else
      cur += c;
  }
  parts.push_back(cur);
  return parts;
}

void set_path(toml::table& doc, const std::string& path, const toml::node& value,
              const std::string& where) {
  const auto parts = split_path(path);
  toml::node* cur = &doc;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    const std::string& p = parts[i];
    if (auto t = cur->as_table()) {
      toml::node* next = t->get(p);
      if (!next) {
        t->insert_or_assign(p, toml::table{});
        next = t->get(p);
      }
      cur = next;
    } else if (auto a = cur->as_array()) {
      const auto k = array_index(p, a->size());
      if (!k)
        throw ConfigError(fmt::format("{}: \"{}\": '{}' is not an index of the array ({})", where,
                                      path, p, index_range(a->size())));
      cur = a->get(*k);
    } else {
      throw ConfigError(fmt::format("{}: \"{}\": '{}' is a value, not a table", where, path,
                                    fmt::join(parts.begin(), parts.begin() + i, ".")));
    }
  }
  const std::string& last = parts.back();
  if (auto t = cur->as_table()) {
    t->insert_or_assign(last, value);
  } else if (auto a = cur->as_array()) {
    const auto k = array_index(last, a->size());
    if (!k)
      throw ConfigError(fmt::format("{}: \"{}\": '{}' is not an index of the array ({})", where,
                                    path, last, index_range(a->size())));
    a->replace(a->cbegin() + static_cast<long>(*k), value);
  } else {
    throw ConfigError(fmt::format("{}: \"{}\": the parent is a value, not a table", where, path));
  }
}

toml::node* get_path(toml::table& doc, const std::string& path) {
  toml::node* cur = &doc;
  for (const auto& p : split_path(path)) {
    if (auto t = cur->as_table()) cur = t->get(p);
    else if (auto a = cur->as_array()) {
      const auto k = array_index(p, a->size());
      cur = k ? a->get(*k) : nullptr;
    } else
      cur = nullptr;
    if (!cur) return nullptr;
  }
  return cur;
}

void erase_path(toml::table& doc, const std::string& path) {
  const auto parts = split_path(path);
  std::string parent;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    if (i) parent += '.';
    parent += parts[i];
  }
  toml::node* p = parent.empty() ? &doc : get_path(doc, parent);
  if (p && p->is_table()) p->as_table()->erase(parts.back());
}

namespace {

// `dir / p` made absolute without touching errors: a name the file system refuses (too long, a
// bad component) stays as written, lexically normalised, so the loader that opens it later says
// which file it could not read instead of a std::filesystem_error escaping here.
std::string absolute_path(const fs::path& dir, const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(dir / p, ec);
  if (ec) c = (dir / p).lexically_normal();
  return c.string();
}

}  // namespace

void absolutize(toml::table& doc, const fs::path& dir) {
  if (auto w = doc["world"].as_table())
    if (auto t = (*w)["track"].as_string()) {
      fs::path p(t->get());
      if (p.is_relative()) *t = absolute_path(dir, p);
    }
  if (auto a = doc["plugin_path"].as_array())
    for (auto& n : *a)
      if (auto s = n.as_string()) {
        fs::path p(s->get());
        if (p.is_relative()) *s = absolute_path(dir, p);
      }
}

}  // namespace detail

namespace {

// A new, empty file in the system's temp folder, named after `config`.
fs::path new_temp_file(const fs::path& config) {
  std::string name = (fs::temp_directory_path() /
                      fmt::format("ramppi-{}-XXXXXX.toml", config.stem().string()))
                         .string();
  const int fd = mkstemps(name.data(), 5);
  if (fd < 0)
    throw std::runtime_error(
        fmt::format("cannot create a file in {} for the --set config: set TMPDIR "
                    "to a folder you can write",
                    fs::temp_directory_path().string()));
  close(fd);
  return name;
}

}  // namespace

fs::path config_with_overrides(const fs::path& config, const std::vector<std::string>& sets,
                               const fs::path& out_file) {
  if (sets.empty()) return config;
  std::vector<detail::Override> overrides;
  for (const std::string& kv : sets) overrides.push_back(detail::parse_override(kv));
  toml::table doc = detail::parse_toml_file(config.string());
  for (size_t i = 0; i < sets.size(); ++i)
    detail::set_path(doc, overrides[i].path, overrides[i].value(), "--set " + sets[i]);
  detail::absolutize(doc, fs::absolute(config).parent_path());
  const fs::path file = out_file.empty() ? new_temp_file(config) : out_file;
  if (file.has_parent_path()) fs::create_directories(file.parent_path());
  errno = 0;
  std::ofstream out(file, std::ios::binary);
  if (!out)
    throw std::runtime_error(fmt::format("cannot write {}: {}: check the folder", file.string(),
                                         std::strerror(errno ? errno : EIO)));
  out << "# " << config.string();
  for (const std::string& kv : sets) out << " --set " << kv;
  out << "\n" << doc << "\n";
  out.close();  // the buffered text reaches the file here: a full disk shows now, not never
  if (!out)
    throw std::runtime_error(fmt::format("cannot write {}: {}: check the free space", file.string(),
                                         std::strerror(errno ? errno : EIO)));
  return file;
}

std::string override_error_message(const std::string& message, const fs::path& written,
                                   const std::vector<std::string>& sets) {
  // "written:LINE:COLUMN: what is wrong"
  const std::string prefix = written.string() + ":";
  if (sets.empty() || message.rfind(prefix, 0) != 0) return message;
  const int line = std::atoi(message.c_str() + prefix.size());
  const size_t rest = message.find(": ", prefix.size());
  if (line <= 0 || rest == std::string::npos) return message;
  toml::table doc;
  try {
    doc = toml::parse_file(written.string());
  } catch (const toml::parse_error&) {
    return message;
  }
  std::map<int, std::string> set_at;  // line -> the last --set there
  for (const std::string& kv : sets) {
    const toml::node* n = detail::get_path(doc, detail::parse_override(kv).path);
    if (n) set_at[static_cast<int>(n->source().begin.line)] = kv;
  }
  const auto it = set_at.find(line);
  if (it == set_at.end()) return message;
  return fmt::format("--set {}: {}", it->second, message.substr(rest + 2));
}

}  // namespace ramppi
