#include "ramppi/config_reader.hpp"

#include <fmt/format.h>

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace ramppi::detail {

std::string where(const std::string& file, const toml::source_region& r) {
  if (r.begin.line == 0) return file;
  return fmt::format("{}:{}:{}", file, r.begin.line, r.begin.column);
}

std::string node_text(const toml::node& n) {
  std::ostringstream os;
  if (auto s = n.as_string()) {
    os << '"' << s->get() << '"';
  } else if (n.is_table()) {
    os << "{...}";
  } else {
    n.visit([&](auto&& v) { os << v; });
  }
  std::string t = os.str();
  if (t.size() > 60) t = t.substr(0, 57) + "...";
  std::replace(t.begin(), t.end(), '\n', ' ');
  return t;
}

static size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string closest(std::string_view key, const std::vector<std::string>& known) {
  std::string best;
  size_t best_d = 3;
  for (const auto& k : known) {
    size_t d = edit_distance(key, k);
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  if (best.empty())
    for (const auto& k : known)
      if (key.size() >= 4 && (k.rfind(key, 0) == 0 || std::string_view(key).rfind(k, 0) == 0))
        return k;
  return best;
}

toml::table parse_toml(std::string_view text, const std::string& file) {
  try {
    return toml::parse(text, std::string_view(file));
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}: TOML syntax error: {}", where(file, e.source()),
                                  e.description()));
  }
}

uint64_t input_file_limit() {
  if (const char* e = std::getenv("RAMPPI_MAX_INPUT_MB")) {
    char* end = nullptr;
    const unsigned long long mb = std::strtoull(e, &end, 10);
    if (end != e && *end == '\0' && mb > 0 && mb <= (1ull << 20)) return mb << 20;
  }
  return 16ull << 20;
}

namespace {

const char* file_type_name(mode_t m) {
  if (S_ISDIR(m)) return "a folder";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a pipe (FIFO)";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

// The size of `file` once it is known to be a regular file within the cap.
uint64_t checked_size(const std::string& file, const char* what) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) {
    const int err = errno;
    if (err == ENOENT || err == ENOTDIR)
      throw ConfigError(fmt::format("{}: cannot open the {} file: check the path", file, what));
    throw ConfigError(fmt::format("{}: cannot open the {} file: {}{}", file, what, std::strerror(err),
                                  err == ENAMETOOLONG ? " (use a shorter path)" : ""));
  }
  if (!S_ISREG(st.st_mode))
    throw ConfigError(fmt::format("{}: is {}, not a {} file: give the path of a TOML file", file,
                                  file_type_name(st.st_mode), what));
  const uint64_t size = static_cast<uint64_t>(st.st_size), cap = input_file_limit();
  if (size > cap)
    throw ConfigError(fmt::format("{}: {} bytes, more than the {} MiB a {} file may have (set "
                                  "RAMPPI_MAX_INPUT_MB to allow more)",
                                  file, size, cap >> 20, what));
  return size;
}

}  // namespace

void check_input_file(const std::string& file, const char* what) { (void)checked_size(file, what); }

std::string read_input_file(const std::string& file, const char* what) {
  const uint64_t size = checked_size(file, what), cap = input_file_limit();
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw ConfigError(fmt::format("{}: cannot open the {} file: {}", file, what, std::strerror(errno)));
  std::string text;
  text.reserve(size);
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<size_t>(in.gcount()));
    if (text.size() > cap)
      throw ConfigError(fmt::format("{}: more than the {} MiB a {} file may have (it grew while "
                                    "read; set RAMPPI_MAX_INPUT_MB to allow more)",
                                    file, cap >> 20, what));
  }
  if (in.bad())
    throw ConfigError(fmt::format("{}: cannot read the {} file: {}", file, what, std::strerror(errno)));
  return text;
}

toml::table parse_toml_file(const std::string& file) {
  return parse_toml(read_input_file(file, "config"), file);
}

TableReader::TableReader(const toml::table& table, std::string file, std::string path)
    : table_(table), file_(std::move(file)), path_(std::move(path)) {}

std::string TableReader::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : fmt::format("{}.{}", path_, key);
}

const toml::node* TableReader::node(std::string_view key) {
  known_.insert(std::string(key));
  return table_.get(key);
}

void TableReader::fail(std::string_view key, std::string_view message) const {
  const toml::node* n = table_.get(key);
  if (!n) fail_here(fmt::format("{}: {}", key_path(key), message));
  throw ConfigError(fmt::format("{}: {} = {}: {}", where(file_, n->source()), key_path(key),
                                node_text(*n), message));
}

void TableReader::fail_here(std::string_view message) const {
  throw ConfigError(fmt::format("{}: {}", where(file_, table_.source()), message));
}

static const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date/time";
  }
}

std::optional<double> TableReader::get_float(std::string_view key) {
  const toml::node* n = node(key);
  if (!n) return std::nullopt;
  if (auto f = n->as_floating_point()) return f->get();
  if (auto i = n->as_integer()) {
    const long long v = i->get();
    if (static_cast<long long>(static_cast<double>(v)) != v)
      fail(key, "integer not exactly representable as a float; write it as a float");
    return static_cast<double>(v);
  }
  fail(key, fmt::format("expected a number, got {}", type_name(*n)));
}

std::optional<long long> TableReader::get_int(std::string_view key) {
  const toml::node* n = node(key);
  if (!n) return std::nullopt;
  if (auto i = n->as_integer()) return i->get();
  if (n->is_floating_point())
    fail(key, "expected an integer, got a float (write it without a decimal point)");
  fail(key, fmt::format("expected an integer, got {}", type_name(*n)));
}

std::optional<bool> TableReader::get_bool(std::string_view key) {
  const toml::node* n = node(key);
  if (!n) return std::nullopt;
  if (auto b = n->as_boolean()) return b->get();
  fail(key, fmt::format("expected true or false, got {}", type_name(*n)));
}

std::optional<std::string> TableReader::get_string(std::string_view key) {
  const toml::node* n = node(key);
  if (!n) return std::nullopt;
  if (auto s = n->as_string()) return s->get();
  fail(key, fmt::format("expected a string, got {}", type_name(*n)));
}

std::optional<std::vector<double>> TableReader::get_float_list(std::string_view key, size_t* row) {
  const toml::node* n = node(key);
  if (!n) return std::nullopt;
  const toml::array* a = n->as_array();
  if (!a) fail(key, fmt::format("expected an array of numbers, got {}", type_name(*n)));
  std::vector<double> out;
  size_t row_len = 0;
  auto number = [&](const toml::node& e) -> double {
    if (auto f = e.as_floating_point()) return f->get();
    if (auto i = e.as_integer()) return static_cast<double>(i->get());
    throw ConfigError(fmt::format("{}: {} = {}: expected numbers in the array, got {}",
                                  where(file_, e.source()), key_path(key), node_text(*n),
                                  type_name(e)));
  };
  for (const toml::node& e : *a) {
    if (auto inner = e.as_array()) {
      if (row_len == 0) row_len = inner->size();
      if (inner->size() != row_len || row_len == 0)
        throw ConfigError(fmt::format("{}: {}: every row must have {} numbers, this one has {}",
                                      where(file_, e.source()), key_path(key), row_len,
                                      inner->size()));
      for (const toml::node& x : *inner) out.push_back(number(x));
    } else {
      if (row_len != 0)
        throw ConfigError(fmt::format("{}: {}: mixes rows and numbers", where(file_, e.source()),
                                      key_path(key)));
      out.push_back(number(e));
    }
  }
  if (row) *row = row_len;
  return out;
}

const toml::table* TableReader::get_table(std::string_view key) {
  const toml::node* n = node(key);
  if (!n) return nullptr;
  if (auto t = n->as_table()) return t;
  fail(key, fmt::format("expected a table, got {}", type_name(*n)));
}

const toml::array* TableReader::get_array(std::string_view key) {
  const toml::node* n = node(key);
  if (!n) return nullptr;
  if (auto t = n->as_array()) return t;
  fail(key, fmt::format("expected an array, got {}", type_name(*n)));
}

void TableReader::require(bool ok, std::string_view key, std::string_view rule) {
  if (!ok) fail(key, rule);
}

void TableReader::allow(std::initializer_list<std::string_view> keys) {
  for (auto k : keys) known_.insert(std::string(k));
}
void TableReader::allow(const std::vector<std::string>& keys) {
  for (const auto& k : keys) known_.insert(k);
}

void TableReader::finish() const {
  std::vector<std::string> known(known_.begin(), known_.end());
  for (const auto& [k, v] : table_) {
    if (known_.count(k.str())) continue;
    std::string hint = closest(k.str(), known);
    std::string list;
    for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
    throw ConfigError(fmt::format(
        "{}: unknown key '{}' in [{}]{}", where(file_, k.source()), k.str(),
        path_.empty() ? "top level" : path_,
        hint.empty() ? fmt::format(" (known keys: {})", list)
                     : fmt::format(" (did you mean '{}'?)", hint)));
  }
}

}  // namespace ramppi::detail
