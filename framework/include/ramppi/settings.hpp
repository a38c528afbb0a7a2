// Declared settings: every setting of the framework, the simulation and the studies is declared
// once (key, type, unit, range, doc, default) in a Settings<T> table over the struct that holds
// it, the way a plugin declares its parameters (sdk/params.hpp). The same table
//   - reads a TOML table into the struct with exact types, refusing a value at its
//     file:line:column (a --set override is a line of a rewritten file, so it reads the same way),
//   - checks a struct however it was made (a ControllerConfig built in C++ is checked by the
//     Controller constructor with the same rules and messages, origin "C++"),
//   - prints itself for docs/config.md and `ramppi config --schema`.
//
//   static const Settings<RunSettings> table = Settings<RunSettings>("run", "the closed loop")
//       .number("duration_s", &RunSettings::duration_s, "s", "hard stop", greater_than(0))
//       .integer("laps", &RunSettings::laps, "", "stop after this many scored laps", at_least(0));
#pragma once
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "ramppi/config_reader.hpp"
#include "ramppi/param_text.hpp"
#include "ramppi/sdk/params.hpp"

namespace ramppi {

// What is wrong with a value: the key (relative to its table) and the rule it breaks.
struct SettingIssue {
  std::string key;
  std::string message;
};

enum class SettingType { Float, Int, Bool, Enum, String, FloatList, IntList, StringList };

struct SettingSpec {
  std::string key;
  SettingType type;
  std::string unit;
  std::string doc;
  ParamRange range;                  // of the value, or of each element of a list
  std::vector<std::string> choices;  // Enum
  std::string default_text;          // TOML, or a phrase ("all cores", "from u_min, u_max")
};

// [lo, hi): for ranges like eta's.
constexpr ParamRange closed_open(double lo, double hi) { return ParamRange{lo, hi, 1, 1, 0, 1}; }

// "must be in [0, 1)", "must be >= 1", "must be finite".
std::string range_rule(const ParamRange& r, bool integer);

// The declarations of one table, without the struct: what the docs and --schema print.
class SettingsSchema {
 public:
  SettingsSchema(std::string table, std::string doc)
      : table_(std::move(table)), doc_(std::move(doc)) {}
  virtual ~SettingsSchema() = default;
  const std::string& table() const { return table_; }
  const std::string& doc() const { return doc_; }
  const std::vector<SettingSpec>& specs() const { return specs_; }
  std::vector<std::string> keys() const;
  // A markdown table: key, type, unit, range, default, meaning.
  std::string markdown() const;

 protected:
  std::string table_, doc_;
  std::vector<SettingSpec> specs_;
};

// Every table the framework declares ([controller], [controller.risk], [controller.cuda]).
std::vector<const SettingsSchema*> framework_settings();

template <class T>
class Settings : public SettingsSchema {
 public:
  using Rule = std::function<std::optional<SettingIssue>(const T&, const ValidateContext&)>;

  Settings(std::string table, std::string doc, T defaults = T{})
      : SettingsSchema(std::move(table), std::move(doc)), defaults_(std::move(defaults)) {}

  template <class F>
  Settings& number(const char* key, F T::*f, const char* unit, const char* doc, ParamRange range) {
    static_assert(std::is_floating_point_v<F>);
    add_spec(key, SettingType::Float, unit, doc, range, fmt::format("{}", defaults_.*f));
    Access a;
    a.read = [f, key, range](detail::TableReader& r, T& out) {
      const double v = *r.get_float(key);
      if (auto m = number_issue(v, range)) r.fail(key, *m);
      out.*f = static_cast<F>(v);
    };
    a.check = [f, range](const T& v) { return number_issue(v.*f, range); };
    a.text = [f](const T& v) { return fmt::format("{}", v.*f); };
    access_.push_back(std::move(a));
    return *this;
  }

  template <class I>
  Settings& integer(const char* key, I T::*f, const char* unit, const char* doc, ParamRange range) {
    static_assert(std::is_integral_v<I>);
    add_spec(key, SettingType::Int, unit, doc, range, fmt::format("{}", defaults_.*f));
    Access a;
    a.read = [f, key, range](detail::TableReader& r, T& out) {
      const long long v = *r.get_int(key);  // 64-bit: checked before narrowing
      if (auto m = integer_issue<I>(v, range)) r.fail(key, *m);
      out.*f = static_cast<I>(v);
    };
    a.check = [f, range](const T& v) {
      return integer_issue<I>(static_cast<long long>(v.*f), range);
    };
    a.text = [f](const T& v) { return fmt::format("{}", v.*f); };
    access_.push_back(std::move(a));
    return *this;
  }

  Settings& flag(const char* key, bool T::*f, const char* doc) {
    add_spec(key, SettingType::Bool, "", doc, any(), defaults_.*f ? "true" : "false");
    Access a;
    a.read = [f, key](detail::TableReader& r, T& out) { out.*f = *r.get_bool(key); };
    a.check = [](const T&) { return std::optional<std::string>(); };
    a.text = [f](const T& v) { return std::string(v.*f ? "true" : "false"); };
    access_.push_back(std::move(a));
    return *this;
  }

  // An enum field; names[i] is the TOML spelling of the enum value i.
  template <class E>
  Settings& choice(const char* key, E T::*f, std::vector<std::string> names, const char* doc) {
    add_spec(key, SettingType::Enum, "", doc, any(),
             fmt::format("\"{}\"", names.at(static_cast<size_t>(defaults_.*f))));
    specs_.back().choices = names;
    Access a;
    a.read = [f, key, names](detail::TableReader& r, T& out) {
      const std::string v = *r.get_string(key);
      for (size_t i = 0; i < names.size(); ++i)
        if (names[i] == v) {
          out.*f = static_cast<E>(i);
          return;
        }
      r.fail(key, fmt::format("must be one of {}", quoted(names)));
    };
    a.check = [f, names](const T& v) -> std::optional<std::string> {
      const auto i = static_cast<long long>(v.*f);
      if (i < 0 || i >= static_cast<long long>(names.size()))
        return fmt::format("must be one of {}", quoted(names));
      return std::nullopt;
    };
    a.text = [f, names](const T& v) {
      const auto i = static_cast<size_t>(v.*f);
      return i < names.size() ? fmt::format("\"{}\"", names[i]) : fmt::format("{}", i);
    };
    access_.push_back(std::move(a));
    return *this;
  }

  // A list of numbers (nested rows are flattened row by row), each element in `range`; its
  // length is a rule's business (it depends on the dynamics). `default_text` says what an
  // absent list means.
  template <class V>
  Settings& list(const char* key, std::vector<V> T::*f, const char* unit, const char* doc,
                 ParamRange range, const char* default_text) {
    add_spec(key, SettingType::FloatList, unit, doc, range, default_text);
    Access a;
    a.read = [f, key, range](detail::TableReader& r, T& out) {
      const std::vector<double> v = *r.get_float_list(key);
      (out.*f).clear();
      for (double x : v) {
        if (auto m = number_issue(x, range)) r.fail(key, "every element " + *m);
        (out.*f).push_back(static_cast<V>(x));
      }
    };
    a.check = [f, range](const T& v) -> std::optional<std::string> {
      for (V x : v.*f)
        if (auto m = number_issue(static_cast<double>(x), range)) return "every element " + *m;
      return std::nullopt;
    };
    a.text = [f](const T& v) {
      std::string o = "[";
      for (size_t i = 0; i < (v.*f).size(); ++i) o += fmt::format("{}{}", i ? ", " : "", (v.*f)[i]);
      return o + "]";
    };
    access_.push_back(std::move(a));
    return *this;
  }

  Settings& text(const char* key, std::string T::*f, const char* doc) {
    add_spec(key, SettingType::String, "", doc, any(), fmt::format("\"{}\"", defaults_.*f));
    Access a;
    a.read = [f, key](detail::TableReader& r, T& out) { out.*f = *r.get_string(key); };
    a.check = [](const T&) { return std::optional<std::string>(); };
    a.text = [f](const T& v) { return fmt::format("\"{}\"", v.*f); };
    access_.push_back(std::move(a));
    return *this;
  }

  // A non-empty list of integers, each in `range`.
  Settings& integers(const char* key, std::vector<long long> T::*f, const char* doc,
                     ParamRange range) {
    std::string def = "[";
    for (size_t i = 0; i < (defaults_.*f).size(); ++i)
      def += fmt::format("{}{}", i ? ", " : "", (defaults_.*f)[i]);
    add_spec(key, SettingType::IntList, "", doc, range, def + "]");
    Access a;
    a.read = [f, key, range](detail::TableReader& r, T& out) {
      const toml::array* arr = r.get_array(key);
      (out.*f).clear();
      for (const toml::node& n : *arr) {
        auto v = n.as_integer();
        if (!v) r.fail(key, "must be a list of integers");
        if (auto m = integer_issue<long long>(v->get(), range)) r.fail(key, "every element " + *m);
        (out.*f).push_back(v->get());
      }
      if ((out.*f).empty()) r.fail(key, "needs at least one value");
    };
    a.check = [f, range](const T& v) -> std::optional<std::string> {
      if ((v.*f).empty()) return std::string("needs at least one value");
      for (long long x : v.*f)
        if (auto m = integer_issue<long long>(x, range)) return "every element " + *m;
      return std::nullopt;
    };
    a.text = [f](const T& v) { return fmt::format("{} values", (v.*f).size()); };
    access_.push_back(std::move(a));
    return *this;
  }

  // A list of strings.
  Settings& strings(const char* key, std::vector<std::string> T::*f, const char* doc) {
    std::string def = "[";
    for (size_t i = 0; i < (defaults_.*f).size(); ++i)
      def += fmt::format("{}\"{}\"", i ? ", " : "", (defaults_.*f)[i]);
    add_spec(key, SettingType::StringList, "", doc, any(), def + "]");
    Access a;
    a.read = [f, key](detail::TableReader& r, T& out) {
      const toml::array* arr = r.get_array(key);
      (out.*f).clear();
      for (const toml::node& n : *arr) {
        auto v = n.as_string();
        if (!v) r.fail(key, "must be a list of strings");
        (out.*f).push_back(v->get());
      }
    };
    a.check = [](const T&) { return std::optional<std::string>(); };
    a.text = [f](const T& v) { return fmt::format("{} values", (v.*f).size()); };
    access_.push_back(std::move(a));
    return *this;
  }

  // What the docs say for the default of the key declared last ("all cores", "the base's").
  Settings& default_is(const char* text) {
    specs_.back().default_text = text;
    return *this;
  }

  // A rule across fields or against the dynamics' dimensions.
  Settings& rule(Rule r) {
    rules_.push_back(std::move(r));
    return *this;
  }

  // Reads each declared key present in the reader's table (exact types, ranges), then runs the
  // rules, each issue located at its key. The reader marks the keys as known; other keys of the
  // table are the caller's (r.finish() refuses what nobody read).
  void read(detail::TableReader& r, T& out, const ValidateContext& ctx) const {
    for (size_t i = 0; i < specs_.size(); ++i)
      if (r.has(specs_[i].key)) access_[i].read(r, out);
      else
        r.allow({specs_[i].key});
    for (const Rule& rule : rules_)
      if (auto issue = rule(out, ctx)) {
        if (issue->key.empty()) r.fail_here(issue->message);
        r.fail(issue->key, issue->message);
      }
  }

  // Every range and rule on a value however it was made; the first issue, or none.
  std::optional<SettingIssue> check(const T& v, const ValidateContext& ctx) const {
    for (size_t i = 0; i < specs_.size(); ++i)
      if (auto m = access_[i].check(v))
        return SettingIssue{specs_[i].key,
                            fmt::format("{} = {}: {}", specs_[i].key, access_[i].text(v), *m)};
    for (const Rule& rule : rules_)
      if (auto issue = rule(v, ctx)) return issue;
    return std::nullopt;
  }

  // The value of a declared key of v as TOML ("0.6", "true", "[2.1, 1.8]"); empty for no such key.
  std::string value_text(const T& v, std::string_view key) const {
    for (size_t i = 0; i < specs_.size(); ++i)
      if (specs_[i].key == key) return access_[i].text(v);
    return {};
  }

  // check() as a ConfigError: "<origin>: table.key = value: rule".
  void require_valid(const T& v, const ValidateContext& ctx, const std::string& origin) const {
    if (auto issue = check(v, ctx)) {
      if (issue->key.empty()) throw ConfigError(fmt::format("{}: {}", origin, issue->message));
      throw ConfigError(fmt::format("{}: {}{}", origin, table_.empty() ? "" : table_ + ".",
                                    issue->message.rfind(issue->key, 0) == 0
                                        ? issue->message
                                        : issue->key + ": " + issue->message));
    }
  }

 private:
  struct Access {
    std::function<void(detail::TableReader&, T&)> read;
    std::function<std::optional<std::string>(const T&)> check;
    std::function<std::string(const T&)> text;
  };

  void add_spec(const char* key, SettingType type, const char* unit, const char* doc,
                ParamRange range, std::string default_text) {
    specs_.push_back(SettingSpec{key, type, unit, doc, range, {}, std::move(default_text)});
  }

  static std::optional<std::string> number_issue(double v, const ParamRange& range) {
    if (!std::isfinite(v) || !in_range(range, v)) return range_rule(range, false);
    const float f = static_cast<float>(v);
    if (!std::isfinite(f) || !in_range(range, static_cast<double>(f)))
      return fmt::format("is {} as a 32-bit float: {}", f, range_rule(range, false));
    return std::nullopt;
  }

  template <class I>
  static std::optional<std::string> integer_issue(long long v, const ParamRange& range) {
    const double lo = static_cast<double>(std::numeric_limits<I>::lowest());
    const double hi = static_cast<double>(std::numeric_limits<I>::max());
    if (!in_range(range, static_cast<double>(v)) || static_cast<double>(v) < lo ||
        static_cast<double>(v) > hi)
      return range.has_lo || range.has_hi ? range_rule(range, true)
                                          : fmt::format("must be in [{}, {}]", lo, hi);
    return std::nullopt;
  }

  static bool in_range(const ParamRange& r, double v) {
    if (r.has_lo && (r.lo_open ? !(v > r.lo) : !(v >= r.lo))) return false;
    if (r.has_hi && (r.hi_open ? !(v < r.hi) : !(v <= r.hi))) return false;
    return true;
  }

  static std::string quoted(const std::vector<std::string>& names) {
    std::string o;
    for (size_t i = 0; i < names.size(); ++i)
      o += fmt::format("{}\"{}\"", i ? (i + 1 == names.size() ? " or " : ", ") : "", names[i]);
    return o;
  }

  std::vector<Access> access_;
  std::vector<Rule> rules_;
  T defaults_;
};

}  // namespace ramppi
