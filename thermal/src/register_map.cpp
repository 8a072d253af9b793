// register_map.cpp — TOML register-map files → RegisterMap (format: docs/register-maps.md).
#include "ats/thermal/register_map.hpp"

#include "ats/thermal/register_map_codec.hpp"
#include "ats/thermal/sim_control.hpp"

#include "ats/input/file.hpp"
#include "ats/input/text.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

namespace ats::thermal {

int RegisterSpec::word_count() const {
  return (encoding == Encoding::int16 || encoding == Encoding::uint16) ? 1 : 2;
}

bool RegisterSpec::covers(int register_address) const {
  return register_address >= address && register_address < address + word_count();
}

std::vector<const RegisterSpec*> RegisterMap::registers() const {
  std::vector<const RegisterSpec*> out{&pv, &setpoint};
  if (product_temp) out.push_back(&*product_temp);
  if (ramp_rate) out.push_back(&*ramp_rate);
  out.push_back(&run.reg);
  if (alarm) out.push_back(&*alarm);
  return out;
}

namespace {

constexpr int kMaxAddress = 65535;

/// The encodings' words in a map file, in the order the error message lists them.
const std::vector<std::pair<std::string, Encoding>>& encoding_words() {
  static const std::vector<std::pair<std::string, Encoding>> words = {{"int16", Encoding::int16},
                                                                      {"uint16", Encoding::uint16},
                                                                      {"int32", Encoding::int32},
                                                                      {"uint32", Encoding::uint32},
                                                                      {"float32", Encoding::float32}};
  return words;
}

std::string encoding_name(Encoding e) {
  for (const auto& [name, encoding] : encoding_words())
    if (encoding == e) return name;
  return "?";
}

std::string raw_range_text(Encoding e) {
  switch (e) {
    case Encoding::int16: return "-32768..32767";
    case Encoding::uint16: return "0..65535";
    case Encoding::int32: return "-2147483648..2147483647";
    case Encoding::uint32: return "0..4294967295";
    case Encoding::float32: return "any integer";
  }
  return "?";
}

// Thrown inside this file only, converted to an Error at parse_register_map's boundary.
struct MapError {
  std::string message;
};

class Parser {
 public:
  explicit Parser(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const toml::source_region& where, const std::string& key_path,
                         const std::string& what) const {
    std::ostringstream s;
    s << file_ << ':' << where.begin.line << ": " << key_path << ": " << what;
    throw MapError{input::printable(s.str())};
  }

  void check_keys(const toml::table& t, const std::string& table_name,
                  const std::set<std::string>& allowed) const {
    for (auto&& [k, v] : t) {
      if (!allowed.count(std::string(k.str()))) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(k.source(), table_name + "." + std::string(k.str()),
             "unknown key (expected one of: " + list + ")");
      }
    }
  }

  const toml::table& table(const toml::table& root, const std::string& name) const {
    const auto* t = root.get_as<toml::table>(name);
    if (!t) fail(root.source(), name, "missing table [" + name + "]");
    return *t;
  }

  std::string str(const toml::table& t, const std::string& tname, const std::string& key,
                  const std::optional<std::string>& fallback = std::nullopt) const {
    const auto* n = t.get(key);
    if (!n) {
      if (fallback) return *fallback;
      fail(t.source(), tname + "." + key, "missing (expected a string)");
    }
    if (!n->is_string()) fail(n->source(), tname + "." + key, "expected a string");
    std::string v = n->value<std::string>().value();
    if (const auto problem = input::one_line_problem(v))
      fail(n->source(), tname + "." + key, "expected one line without control characters: " + *problem);
    return v;
  }

  std::int64_t integer(const toml::table& t, const std::string& tname, const std::string& key,
                       std::int64_t lo, std::int64_t hi,
                       std::optional<std::int64_t> fallback = std::nullopt) const {
    const auto* n = t.get(key);
    if (!n) {
      if (fallback) return *fallback;
      fail(t.source(), tname + "." + key, "missing (expected an integer)");
    }
    if (!n->is_integer()) fail(n->source(), tname + "." + key, "expected an integer");
    auto v = n->value<std::int64_t>().value();
    if (v < lo || v > hi)
      fail(n->source(), tname + "." + key,
           "expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " +
               std::to_string(v));
    return v;
  }

  template <class E>
  E word(const toml::table& t, const std::string& tname, const std::string& key,
         const std::vector<std::pair<std::string, E>>& words, std::optional<E> fallback) const {
    const auto* n = t.get(key);
    if (!n) {
      if (fallback) return *fallback;
    }
    std::string list;
    for (const auto& w : words) list += (list.empty() ? "" : " | ") + ("\"" + w.first + "\"");
    if (!n) fail(t.source(), tname + "." + key, "missing (expected " + list + ")");
    if (!n->is_string()) fail(n->source(), tname + "." + key, "expected " + list);
    auto v = n->value<std::string>().value();
    for (const auto& w : words)
      if (w.first == v) return w.second;
    fail(n->source(), tname + "." + key, "expected " + list + ", got \"" + v + "\"");
  }

  RegisterSpec spec(const toml::table& root, const std::string& name, bool with_run_values) const {
    const auto& t = table(root, name);
    std::set<std::string> allowed{"address", "type", "encoding", "word_order", "decimals",
                                  "scale",   "access", "units",   "source"};
    if (with_run_values) {
      allowed.insert("run_value");
      allowed.insert("stop_value");
      allowed.insert("remote_restore");
    }
    check_keys(t, name, allowed);
    RegisterSpec s;
    s.name = name;
    s.line = static_cast<int>(t.source().begin.line);
    s.type = word<RegisterType>(t, name, "type",
                                {{"holding", RegisterType::holding}, {"input", RegisterType::input}},
                                RegisterType::holding);
    s.encoding = word<Encoding>(t, name, "encoding", encoding_words(), std::nullopt);
    const int max_first = kMaxAddress - (s.word_count() - 1);
    s.address = static_cast<int>(integer(t, name, "address", 0, max_first));
    if (s.word_count() == 2) {
      s.word_order = word<WordOrder>(t, name, "word_order",
                                     {{"big", WordOrder::big}, {"little", WordOrder::little}},
                                     std::nullopt);
    } else if (t.get("word_order")) {
      fail(t.get("word_order")->source(), name + ".word_order",
           "only for 32-bit encodings (int32, uint32, float32)");
    }
    const auto* dec = t.get("decimals");
    const auto* sc = t.get("scale");
    if (dec && sc) fail(sc->source(), name + ".scale", "give decimals or scale, not both");
    if (dec) {
      s.scale = std::pow(10.0, -static_cast<double>(integer(t, name, "decimals", 0, 6)));
    } else if (sc) {
      if (!sc->is_number()) fail(sc->source(), name + ".scale", "expected a number");
      s.scale = sc->value<double>().value();
      if (!(s.scale > 0.0) || !std::isfinite(s.scale))
        fail(sc->source(), name + ".scale", "expected a finite number > 0");
    }
    s.access = word<Access>(t, name, "access",
                            {{"read_only", Access::read_only}, {"read_write", Access::read_write}},
                            std::nullopt);
    if (s.type == RegisterType::input && s.access == Access::read_write)
      fail(t.get("access")->source(), name + ".access",
           "input registers are read-only (use type = \"holding\")");
    s.units = word<Units>(t, name, "units",
                          {{"none", Units::none},
                           {"degC", Units::deg_c},
                           {"degF", Units::deg_f},
                           {"degC_per_min", Units::deg_c_per_min},
                           {"degC_per_h", Units::deg_c_per_h},
                           {"degF_per_min", Units::deg_f_per_min}},
                          std::nullopt);
    if (t.get("source")) str(t, name, "source");
    if (sim_control::contains(s.address) || sim_control::contains(s.address + s.word_count() - 1))
      fail(t.get("address")->source(), name + ".address",
           "inside the simulator control block " + std::to_string(sim_control::kBase) + ".." +
               std::to_string(sim_control::kBase + sim_control::kCount - 1) +
               " (reserved, see docs/register-maps.md)");
    return s;
  }

  void require(const toml::table& root, const RegisterSpec& s, bool temp, bool rate, bool writable,
               bool integer_only) const {
    const auto& t = table(root, s.name);
    auto units_src = t.get("units")->source();
    const bool is_temp = s.units == Units::deg_c || s.units == Units::deg_f;
    const bool is_rate = s.units == Units::deg_c_per_min || s.units == Units::deg_c_per_h ||
                         s.units == Units::deg_f_per_min;
    if (temp && !is_temp) fail(units_src, s.name + ".units", "expected \"degC\" | \"degF\"");
    if (rate && !is_rate)
      fail(units_src, s.name + ".units",
           "expected \"degC_per_min\" | \"degC_per_h\" | \"degF_per_min\"");
    if (!temp && !rate && s.units != Units::none)
      fail(units_src, s.name + ".units", "expected \"none\"");
    auto access_src = t.get("access")->source();
    if (writable && s.access != Access::read_write)
      fail(access_src, s.name + ".access", "expected \"read_write\" (the driver writes it)");
    if (!writable && s.name != "alarm" && s.access != Access::read_only)
      fail(access_src, s.name + ".access", "expected \"read_only\" (a measured value)");
    if (integer_only && s.encoding == Encoding::float32)
      fail(t.get("encoding")->source(), s.name + ".encoding",
           "expected an integer encoding (int16, uint16, int32, uint32)");
  }

  RegisterMap parse(std::string_view text) const {
    if (const auto bad = input::first_text_issue(text)) {
      throw MapError{file_ + ':' + std::to_string(bad->line) + ':' + std::to_string(bad->column) + ": " +
                     bad->message + "; a register map is UTF-8 text without control characters"};
    }
    toml::table root;
    try {
      root = toml::parse(text, file_);
    } catch (const toml::parse_error& e) {
      std::ostringstream s;
      s << file_ << ':' << e.source().begin.line << ": " << e.description();
      throw MapError{input::printable(s.str())};
    }
    check_keys(root, "(top level)",
               {"controller", "pv", "setpoint", "product_temp", "ramp_rate", "run", "alarm"});
    RegisterMap m;
    const auto& c = table(root, "controller");
    check_keys(c, "controller", {"model", "source", "verified", "unit_id", "notes"});
    m.model = str(c, "controller", "model");
    m.source = str(c, "controller", "source");
    if (c.get("notes")) str(c, "controller", "notes");
    const auto* ver = c.get("verified");
    if (!ver || !ver->is_boolean())
      fail(ver ? ver->source() : c.source(), "controller.verified",
           "expected true | false (false until checked against the manual)");
    m.verified = ver->value<bool>().value();
    m.default_unit_id = static_cast<int>(integer(c, "controller", "unit_id", 1, 247, 1));

    m.pv = spec(root, "pv", false);
    require(root, m.pv, true, false, false, false);
    m.setpoint = spec(root, "setpoint", false);
    require(root, m.setpoint, true, false, true, false);
    if (root.get("product_temp")) {
      m.product_temp = spec(root, "product_temp", false);
      require(root, *m.product_temp, true, false, false, false);
    }
    if (root.get("ramp_rate")) {
      m.ramp_rate = spec(root, "ramp_rate", false);
      require(root, *m.ramp_rate, false, true, true, false);
    }
    m.run.reg = spec(root, "run", true);
    require(root, m.run.reg, false, false, true, true);
    const auto& rt = table(root, "run");
    m.run.run_value = integer(rt, "run", "run_value", -2147483648LL, 4294967295LL);
    m.run.stop_value = integer(rt, "run", "stop_value", -2147483648LL, 4294967295LL);
    for (const char* key : {"run_value", "stop_value"}) {
      // Checked here, not at start(): a value the register cannot hold would only fail
      // when the station first tries to start or stop the chamber.
      const std::int64_t v = std::string_view(key) == "run_value" ? m.run.run_value : m.run.stop_value;
      if (!encode_raw(m.run.reg, v))
        fail(rt.get(key)->source(), std::string("run.") + key,
             "expected an integer the run register's encoding " + encoding_name(m.run.reg.encoding) + " holds (" +
                 raw_range_text(m.run.reg.encoding) + "), got " + std::to_string(v));
    }
    if (m.run.run_value == m.run.stop_value)
      fail(rt.get("stop_value")->source(), "run.stop_value", "must differ from run.run_value");
    if (const auto* rr = rt.get("remote_restore")) {
      if (!rr->is_boolean()) fail(rr->source(), "run.remote_restore", "expected true | false");
      m.run.remote_restore = rr->value<bool>().value();
    }
    if (root.get("alarm")) {
      m.alarm = spec(root, "alarm", false);
      require(root, *m.alarm, false, false, false, true);
    }
    check_overlaps(root, m);
    return m;
  }

  void check_overlaps(const toml::table& root, const RegisterMap& m) const {
    auto regs = m.registers();
    for (size_t i = 0; i < regs.size(); ++i)
      for (size_t j = 0; j < i; ++j) {
        const auto& a = *regs[i];
        const auto& b = *regs[j];
        if (a.type != b.type) continue;
        if (a.address < b.address + b.word_count() && b.address < a.address + a.word_count())
          fail(table(root, a.name).get("address")->source(), a.name + ".address",
               "overlaps " + b.name + " (" + std::to_string(b.address) + ")");
      }
  }

 private:
  std::string file_;
};

}  // namespace

Result<RegisterMap> parse_register_map(std::string_view toml_text, const std::string& source_name) {
  try {
    return Parser(source_name).parse(toml_text);
  } catch (const MapError& e) {
    return fatal(e.message);
  }
}

Result<RegisterMap> load_register_map(const std::string& path) {
  auto text = input::read_regular_file(path, input::kMaxConfigFileBytes);
  if (!text) return fatal(path + ": cannot read register map file: " + text.error().message);
  auto r = parse_register_map(*text, path);
  if (!r) return r;
  RegisterMap m = r.value();
  m.name = std::filesystem::path(path).stem().string();
  m.file = path;
  return m;
}

std::string builtin_register_map_dir() { return std::string(ATS_SOURCE_DIR) + "/thermal/register-maps"; }

std::vector<std::string> builtin_register_map_names() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(builtin_register_map_dir(), ec))
    if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

Result<std::string> find_register_map(std::string_view name_or_path, const std::string& plan_dir) {
  namespace fs = std::filesystem;
  std::string ref(name_or_path);
  if (ref.empty()) return fatal("register map: empty name (expected a name like \"watlow-f4\" or a path)");
  const bool bare = ref.find('/') == std::string::npos &&
                    !(ref.size() > 5 && ref.compare(ref.size() - 5, 5, ".toml") == 0);
  fs::path p = bare ? fs::path(builtin_register_map_dir()) / (ref + ".toml")
                    : (fs::path(ref).is_absolute() ? fs::path(ref) : fs::path(plan_dir) / ref);
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    std::string msg = "register map \"" + ref + "\": no file " + p.string();
    if (bare) {
      std::string names;
      for (const auto& n : builtin_register_map_names()) names += (names.empty() ? "" : ", ") + n;
      msg += " (shipped maps: " + names + ")";
    }
    return fatal(msg);
  }
  return p.lexically_normal().string();
}

}  // namespace ats::thermal
