// export_cli_test.cpp — `ats export` end to end: a database with real fits (simulated data,
// ats::fit::fit_thermal_model, stored with insert_fit), the `ats` binary run as a child, and
// what it leaves behind (files, coefficient_sets rows), checked with the C++ decoder and the
// loader's Python parser.
#include "ats/db/database.hpp"
#include "ats/db/fits.hpp"
#include "ats/db/repository.hpp"
#include "ats/fit/fit_json.hpp"
#include "ats/fit/thermal_fit.hpp"
#include "ats/reports/coeff_blob.hpp"
#include "ats/reports/coeff_export.hpp"

#include <gtest/gtest.h>

#include <pwd.h>
#include <unistd.h>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace fs = std::filesystem;
using namespace ats;

namespace {

constexpr const char* kSerial = "QA-2026-00417";
constexpr double kNoiseG = 5e-6;  // DOMAIN.md illustrative per-reading noise

struct TempDir {
  fs::path path;
  TempDir() {
    std::string templ = (fs::temp_directory_path() / "ats-export-XXXXXX").string();
    path = ::mkdtemp(templ.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Ran {
  int code = -1;
  std::string out, err;
};

/// Runs build/bin/ats with `args` in directory `cwd`, USER=`user`; waits for it.
Ran run_ats(const std::vector<std::string>& args, const fs::path& cwd, const std::string& user = "tester") {
  const fs::path out = cwd / ".stdout", err = cwd / ".stderr";
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(cwd.c_str()) != 0) ::_exit(126);
    ::dup2(::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), 1);
    ::dup2(::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), 2);
    ::setenv("USER", user.c_str(), 1);
    ::unsetenv("ATS_DB");
    std::string exe = std::string(ATS_BIN_DIR) + "/ats";
    std::vector<char*> argv{exe.data()};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  Ran r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
  fs::remove(out);
  fs::remove(err);
  return r;
}

/// One simulated thermal cycle (device sensor, 20 → 70 → −40 → 20 °C, a sample every 0.5 °C)
/// of K0 = 1 mg + 20 µg/°C, K1 = 1.3 mA/g·(1 + 150 ppm/°C); `two_soaks`: 100 samples at 0 °C, 100 at 50 °C.
fit::FitDataset simulate(std::vector<double> orientations_g, bool two_soaks = false) {
  fit::FitDataset d;
  d.device_serial = kSerial;
  std::mt19937 rng(417);
  std::normal_distribution<double> noise(0.0, kNoiseG);
  std::vector<double> temps;
  if (two_soaks) {
    temps.assign(100, 0.0);
    temps.insert(temps.end(), 100, 50.0);
  }
  for (double t = 20.0; !two_soaks && t < 70.0; t += 0.5) temps.push_back(t);
  for (double t = 70.0; !two_soaks && t > -40.0; t -= 0.5) temps.push_back(t);
  for (double t = -40.0; !two_soaks && t <= 20.0; t += 0.5) temps.push_back(t);
  for (std::size_t i = 0; i < temps.size(); ++i) {
    fit::FitSample s;
    s.time_s = 30.0 * static_cast<double>(i);
    s.input_g = orientations_g[i % orientations_g.size()];
    s.device_temp_c = s.case_temp_c = temps[i];
    const double dt = temps[i] - 25.0;
    s.output = 1.3 * (1.0 + 150e-6 * dt) * (1e-3 + 20e-6 * dt + s.input_g + noise(rng));
    d.samples.push_back(s);
  }
  return d;
}

/// Fit JSON text of a fit with fixed orders; `nominal_k1` for a one-orientation (bias-only) fit.
std::string fit_json(const fit::FitDataset& d, int bias_order, int sf_order, std::optional<double> nominal_k1 = {}) {
  fit::FitOptions o = fit::with_fixed_orders({}, bias_order, sf_order);
  o.hysteresis = false;
  o.nominal_k1_per_g = nominal_k1;
  auto r = fit::fit_thermal_model(d, o);
  EXPECT_TRUE(r) << (r ? "" : r.error().message);
  return r ? fit::to_json(r.value()).dump() : "{}";
}

const std::string& good_fit() {
  static const std::string j = fit_json(simulate({1.0, -1.0}), 2, 1);
  return j;
}

class ExportCli : public ::testing::Test {
 protected:
  TempDir dir;
  fs::path db_file = dir.path / "ats.db";
  db::RowId run_id = 0;

  void SetUp() override {
    auto d = db::Database::open(db_file);
    ASSERT_TRUE(d);
    auto run = db::create_run(d.value(), db::NewRun{"st1", "op", "plan.toml", "", "", "", ""});
    ASSERT_TRUE(run);
    run_id = run.value().id;
  }

  /// Adds a device with serial `serial` and, when `fit` is not empty, one fit row for it
  /// (`incomplete`: as `ats fit --allow-incomplete` stores a fit of an aborted run).
  db::RowId add_device(const std::string& serial, const std::string& fit = "", db::RowId* fit_id = nullptr,
                       bool incomplete = false) {
    auto d = db::Database::open(db_file);
    auto dev = db::upsert_device(d.value(), db::DeviceInfo{serial, "QPA-14", "L1"});
    EXPECT_TRUE(dev);
    if (!fit.empty()) {
      std::string text = fit;
      for (std::size_t at; (at = text.find(kSerial)) != std::string::npos && serial != kSerial;)
        text.replace(at, std::string(kSerial).size(), serial);
      const db::RowId runs[] = {run_id};
      db::NewFit nf;
      nf.model = "poly_bias_sf";
      nf.result_json = text;
      nf.device_id = dev.value();
      nf.incomplete = incomplete;
      auto id = db::insert_fit(d.value(), nf, runs);
      EXPECT_TRUE(id) << (id ? "" : id.error().message);
      if (fit_id != nullptr && id) *fit_id = id.value();
    }
    return dev.value();
  }

  std::vector<db::CoefficientSetRecord> exports(db::RowId device_id) {
    auto d = db::Database::open(db_file);
    return db::coefficient_sets_for_device(d.value(), device_id).value();
  }

  Ran ats(std::vector<std::string> args) {
    args.insert(args.begin(), "export");
    args.push_back("--db");
    args.push_back(db_file.string());
    return run_ats(args, dir.path);
  }
};

reports::CoefficientSet decode(const std::string& bytes) {
  auto s = reports::decode_blob(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
  EXPECT_TRUE(s) << (s ? "" : s.error().message);
  return s ? s.value() : reports::CoefficientSet{};
}

TEST_F(ExportCli, EachFormatIsWrittenAndRecordedWithTheBlobItCarriesItsCrcPathAndExporter) {
  db::RowId fit_id = 0;
  const db::RowId dev = add_device(kSerial, good_fit(), &fit_id);
  const struct { const char* format; const char* file; } cases[] = {{"bin", "u.bin"}, {"c", "u.h"}, {"json", "u.json"}};
  for (const auto& c : cases) {
    const Ran r = ats({"--device", kSerial, "--format", c.format, "-o", (dir.path / c.file).string(), "--by", "alice"});
    ASSERT_EQ(r.code, 0) << c.format << ": " << r.err;
  }
  const auto rows = exports(dev);
  ASSERT_EQ(rows.size(), 3u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& row = rows[i];
    const fs::path file = dir.path / cases[i].file;
    const reports::CoefficientSet set = decode(row.blob);
    EXPECT_EQ(set.device_serial, kSerial);
    EXPECT_EQ(set.model, "QPA-14");
    EXPECT_EQ(set.fit_id, static_cast<std::uint64_t>(fit_id));
    EXPECT_EQ(row.fit_id, fit_id);
    EXPECT_EQ(row.format, std::string("ats-coef-v1-") + cases[i].format);
    EXPECT_EQ(row.exported_by, "alice");
    EXPECT_EQ(fs::path(row.output_path), fs::absolute(file));
    std::uint32_t stored_crc = 0;
    std::memcpy(&stored_crc, row.blob.data() + row.blob.size() - 4, 4);  // little-endian host
    ASSERT_TRUE(row.crc32.has_value());
    EXPECT_EQ(*row.crc32, stored_crc);
    // the file is exactly the recorded set in its format
    const std::string content = slurp(file);
    const std::string expected = i == 0   ? row.blob
                                 : i == 1 ? reports::to_c_header(set).value()
                                          : reports::to_json(set).dump(2) + "\n";
    EXPECT_EQ(content, expected) << cases[i].format;
  }
}

TEST_F(ExportCli, DefaultIsTheCurrentFitWrittenUnderOutExportBySerialAndFitAndExportedByTheLoginName) {
  db::RowId first = 0, latest = 0;
  const db::RowId dev = add_device(kSerial, good_fit(), &first);
  add_device(kSerial, good_fit(), &latest);
  ASSERT_GT(latest, first);
  const Ran r = ats({"--device", kSerial, "--format", "bin"});
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path expected = dir.path / "out" / "export" / (std::string(kSerial) + "-fit" + std::to_string(latest) + ".bin");
  ASSERT_TRUE(fs::exists(expected)) << r.out;
  EXPECT_EQ(decode(slurp(expected)).fit_id, static_cast<std::uint64_t>(latest));
  const auto rows = exports(dev);
  ASSERT_EQ(rows.size(), 1u);
  // The login name, not $USER (the child runs with USER=tester): anyone can set $USER.
  char login[256] = {};
  const passwd* pw = getpwuid(geteuid());
  const std::string expected_by = getlogin_r(login, sizeof login) == 0 && login[0] != '\0' ? login
                                  : pw != nullptr                                          ? pw->pw_name
                                                                                           : "unknown";
  ASSERT_NE(expected_by, "tester");
  EXPECT_EQ(rows[0].exported_by, expected_by);
  EXPECT_NE(r.out.find("recorded as coefficient set"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not compensated by firmware: K2 undetermined"), std::string::npos) << r.out;
  // nothing else left in the directory (no temporary file)
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(expected.parent_path())) ++entries;
  EXPECT_EQ(entries, 1u);
}

TEST_F(ExportCli, TheSameFitExportsTheSameBytesStampedWithTheFitsTime) {
  const db::RowId dev = add_device(kSerial, good_fit());
  ASSERT_EQ(ats({"--device", kSerial, "--format", "bin", "-o", (dir.path / "a.bin").string()}).code, 0);
  ::sleep(1);  // a second later: an export stamped with its own time would differ
  ASSERT_EQ(ats({"--device", kSerial, "--format", "bin", "-o", (dir.path / "b.bin").string()}).code, 0);
  EXPECT_EQ(slurp(dir.path / "a.bin"), slurp(dir.path / "b.bin"));
  const auto rows = exports(dev);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].crc32, rows[1].crc32);
  auto d = db::Database::open(db_file);
  const auto fit = db::fits_for_device(d.value(), dev).value().front();
  EXPECT_EQ(reports::format_utc(decode(rows[0].blob).created_unix_s), fit.created_at_utc.substr(0, 19) + "Z");
}

TEST_F(ExportCli, TheCurrentFitIsTheFullRangeOneNotANewerHalfRangeFit) {
  // GIVEN a full-range fit, then a newer one whose data covered only 17.5 .. 74.9 °C
  db::RowId full = 0, half = 0;
  add_device(kSerial, good_fit(), &full);
  auto half_fit = nlohmann::json::parse(good_fit());
  half_fit["temp_range_c"] = {17.5, 74.9};
  add_device(kSerial, half_fit.dump(), &half);
  ASSERT_GT(half, full);
  // WHEN exported without --fit THEN the full-range fit goes out
  const Ran r = ats({"--device", kSerial, "--format", "bin", "-o", (dir.path / "u.bin").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(decode(slurp(dir.path / "u.bin")).fit_id, static_cast<std::uint64_t>(full));
  // and asking for the other one says it is not the current fit
  const Ran other = ats({"--device", kSerial, "--fit", std::to_string(half), "--format", "bin", "-o",
                         (dir.path / "h.bin").string()});
  ASSERT_EQ(other.code, 0) << other.err;
  EXPECT_NE(other.out.find("is not the device's current fit (fit " + std::to_string(full)), std::string::npos)
      << other.out;
}

TEST_F(ExportCli, AnIncompleteFitIsExportedOnlyWithForce) {
  db::RowId fit_id = 0;
  const db::RowId dev = add_device(kSerial, good_fit(), &fit_id, /*incomplete=*/true);
  const fs::path out = dir.path / "x.bin";
  const Ran plain = ats({"--device", kSerial, "--format", "bin", "-o", out.string()});
  EXPECT_EQ(plain.code, 1);
  EXPECT_NE(plain.err.find("has only incomplete fits"), std::string::npos) << plain.err;
  const Ran named = ats({"--device", kSerial, "--fit", std::to_string(fit_id), "--format", "bin", "-o", out.string()});
  EXPECT_EQ(named.code, 1);
  EXPECT_NE(named.err.find("is incomplete"), std::string::npos) << named.err;
  EXPECT_NE(named.err.find("--force"), std::string::npos) << named.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(exports(dev).empty());
  const Ran forced = ats({"--device", kSerial, "--fit", std::to_string(fit_id), "--format", "bin", "--force", "-o",
                          out.string()});
  EXPECT_EQ(forced.code, 0) << forced.err;
  EXPECT_EQ(exports(dev).size(), 1u);
}

TEST_F(ExportCli, StdoutExportCarriesTheBlobAndIsRecordedWithAnEmptyPath) {
  const db::RowId dev = add_device(kSerial, good_fit());
  const Ran r = ats({"--device", kSerial, "--format", "bin", "-o", "-"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = exports(dev);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(r.out, rows[0].blob);
  EXPECT_EQ(rows[0].output_path, "");
  EXPECT_NE(r.err.find("-> stdout"), std::string::npos) << r.err;
}

TEST_F(ExportCli, DeviceWithoutAFitIsRefusedNamingTheDeviceAndNothingIsWrittenOrRecorded) {
  const db::RowId dev = add_device("QA-NOFIT");
  const fs::path out = dir.path / "x.bin";
  const Ran r = ats({"--device", "QA-NOFIT", "--format", "bin", "-o", out.string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("device QA-NOFIT has no fit"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(exports(dev).empty());
  const Ran unknown = ats({"--device", "QA-NOSUCH", "--format", "bin", "-o", out.string()});
  EXPECT_EQ(unknown.code, 1);
  EXPECT_NE(unknown.err.find("device 'QA-NOSUCH' not found in"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("nothing written"), std::string::npos) << unknown.err;
}

TEST_F(ExportCli, FitOfAnotherDeviceOrNoSuchFitIsRefused) {
  db::RowId other_fit = 0;
  const db::RowId dev = add_device(kSerial, good_fit());
  add_device("QA-OTHER", good_fit(), &other_fit);
  const fs::path out = dir.path / "x.bin";
  const Ran r = ats({"--device", kSerial, "--fit", std::to_string(other_fit), "--format", "bin", "-o", out.string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("fit " + std::to_string(other_fit) + " belongs to device QA-OTHER, not " + kSerial),
            std::string::npos)
      << r.err;
  const Ran missing = ats({"--device", kSerial, "--fit", "999", "--format", "bin", "-o", out.string()});
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("fit 999 not found in"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(exports(dev).empty());
}

TEST_F(ExportCli, FitWithAnUndeterminedTermOrNoScaleFactorIsRefusedAndAnExistingFileIsLeftAlone) {
  const fs::path out = dir.path / "unit.bin";
  std::ofstream(out) << "previous export";
  // two temperatures cannot separate a quadratic bias term: b2 undetermined
  const db::RowId a = add_device("QA-UNDET", fit_json(simulate({1.0, -1.0}, true), 2, 0));
  const db::RowId b = add_device("QA-BIASONLY", fit_json(simulate({0.0}), 1, 0, 1.3));
  const Ran undet = ats({"--device", "QA-UNDET", "--format", "bin", "-o", out.string()});
  EXPECT_EQ(undet.code, 1);
  EXPECT_NE(undet.err.find("b2 is undetermined: "), std::string::npos) << undet.err;
  EXPECT_NE(undet.err.find("nothing written"), std::string::npos) << undet.err;
  const Ran bias_only = ats({"--device", "QA-BIASONLY", "--format", "json", "-o", out.string()});
  EXPECT_EQ(bias_only.code, 1);
  EXPECT_NE(bias_only.err.find("scale factor not determined: "), std::string::npos) << bias_only.err;
  EXPECT_EQ(slurp(out), "previous export");
  EXPECT_TRUE(exports(a).empty());
  EXPECT_TRUE(exports(b).empty());
}

TEST_F(ExportCli, WhenTheRecordCannotBeWrittenTheFileIsRemovedAndTheExitCodeIsThree) {
  const db::RowId dev = add_device(kSerial, good_fit());
  {
    auto d = db::Database::open(db_file);
    ASSERT_TRUE(d.value().exec("CREATE TRIGGER refuse BEFORE INSERT ON coefficient_sets "
                               "BEGIN SELECT RAISE(ABORT, 'refused by test trigger'); END;"));
  }
  const fs::path out = dir.path / "exp" / "unit.bin";
  fs::create_directories(out.parent_path());  // -o into a missing folder is refused (exit 2)
  const Ran r = ats({"--device", kSerial, "--format", "bin", "-o", out.string()});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("refused by test trigger"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::is_empty(out.parent_path())) << "temporary file left behind";
  EXPECT_TRUE(exports(dev).empty());
}

TEST_F(ExportCli, CheckPrintsAnExportedBlobAndNamesItsRecordAndTheLoaderAcceptsIt) {
  add_device(kSerial, good_fit());
  const fs::path out = dir.path / "unit.bin";
  ASSERT_EQ(ats({"--device", kSerial, "--format", "bin", "-o", out.string(), "--by", "bob"}).code, 0);
  const Ran check = ats({"--check", out.string(), "--serial", kSerial});
  EXPECT_EQ(check.code, 0) << check.err;
  EXPECT_NE(check.out.find("valid coefficient blob"), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("coefficient set 1 of QA-2026-00417"), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("by bob"), std::string::npos) << check.out;
  const Ran other = ats({"--check", out.string(), "--serial", "QA-OTHER"});
  EXPECT_EQ(other.code, 1);
  EXPECT_NE(other.err.find("SERIAL_MISMATCH"), std::string::npos) << other.err;

  // The loader's own parser (reports/loader/ats_load.py) accepts the blob.
  const std::string py = "import sys; sys.path.insert(0, '" + std::string(ATS_SOURCE_DIR) +
                         "/reports/loader'); import ats_load; "
                         "print(ats_load.parse_blob(open(sys.argv[1], 'rb').read())['device_serial'])";
  const std::string cmd = "/usr/bin/python3 -c \"" + py + "\" '" + out.string() + "'";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char line[128] = {};
  const bool got = std::fgets(line, sizeof line, p) != nullptr;
  EXPECT_EQ(::pclose(p), 0);
  ASSERT_TRUE(got);
  EXPECT_EQ(std::string(line), std::string(kSerial) + "\n");
}

TEST_F(ExportCli, CheckRejectsCorruptedTruncatedAndWrongVersionBlobsWithTheReason) {
  add_device(kSerial, good_fit());
  const fs::path good = dir.path / "unit.bin";
  ASSERT_EQ(ats({"--device", kSerial, "--format", "bin", "-o", good.string()}).code, 0);
  const std::string blob = slurp(good);
  auto with_crc = [](std::string b) {
    const auto crc = reports::crc32_ieee(std::span(reinterpret_cast<const std::uint8_t*>(b.data()), b.size() - 4));
    std::memcpy(b.data() + b.size() - 4, &crc, 4);  // little-endian host
    return b;
  };
  std::string corrupted = blob, truncated = blob.substr(0, blob.size() - 9), version = blob;
  corrupted[190] ^= 0x10;
  version[4] = 3;
  version = with_crc(version);
  const struct { const char* name; std::string bytes; const char* reason; } cases[] = {
      {"corrupted", corrupted, "CRC_MISMATCH"}, {"truncated", truncated, "TRUNCATED"},
      {"version", version, "UNSUPPORTED_VERSION"}};
  for (const auto& c : cases) {
    const fs::path f = dir.path / (std::string(c.name) + ".bin");
    std::ofstream(f, std::ios::binary) << c.bytes;
    const Ran r = ats({"--check", f.string()});
    EXPECT_EQ(r.code, 1) << c.name;
    EXPECT_NE(r.err.find(f.string() + ": blob rejected: " + c.reason + ": "), std::string::npos) << r.err;
  }
}

TEST_F(ExportCli, ListShowsWhatWasExportedWhenByWhomWithItsCrc) {
  const db::RowId dev = add_device(kSerial, good_fit());
  ASSERT_EQ(ats({"--device", kSerial, "--format", "bin", "-o", (dir.path / "a.bin").string(), "--by", "carol"}).code, 0);
  ASSERT_EQ(ats({"--device", kSerial, "--format", "c", "-o", (dir.path / "a.h").string(), "--by", "dave"}).code, 0);
  const Ran r = ats({"--list", "--device", kSerial, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  const auto rows = exports(dev);
  ASSERT_EQ(doc["exports"].size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    char crc[11];
    std::snprintf(crc, sizeof crc, "0x%08X", static_cast<unsigned>(*rows[i].crc32));
    EXPECT_EQ(doc["exports"][i]["crc32"], crc);
    EXPECT_EQ(doc["exports"][i]["exported_at"], rows[i].exported_at_utc);
  }
  EXPECT_EQ(doc["exports"][0]["exported_by"], "carol");
  EXPECT_EQ(doc["exports"][1]["exported_by"], "dave");
  const Ran text = ats({"--list", "--device", kSerial});
  EXPECT_EQ(text.code, 0);
  EXPECT_NE(text.out.find("2 export(s)"), std::string::npos) << text.out;
}

TEST_F(ExportCli, MissingDeviceOrFormatOrConflictingModesAreUsageErrors) {
  EXPECT_EQ(ats({"--format", "bin"}).code, 2);
  EXPECT_EQ(ats({"--device", kSerial}).code, 2);
  EXPECT_EQ(ats({"--device", kSerial, "--format", "hex"}).code, 2);
  EXPECT_EQ(ats({"--check", "x.bin", "--device", kSerial}).code, 2);
}

}  // namespace
