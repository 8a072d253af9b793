// espec_protocol_test.cpp — the shipped ESPEC protocol file loads; a bad one is
// refused with file:line: table.key and what was expected; the simulator
// answers the command set over the chamber model as the file says.
#include "ats/thermal/chamber_model.hpp"
#include "ats/thermal/espec_codec.hpp"
#include "ats/thermal/espec_protocol.hpp"
#include "ats/thermal/espec_simulator.hpp"

#include "ats/test/files.hpp"
#include "ats/test/text_edit.hpp"
#include "ats/test/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace espec_protocol_test {

using ::testing::HasSubstr;
using namespace ats::thermal;

std::string p300_text() { return ats::test::read_file(builtin_protocol_dir() + "/espec-p300.toml"); }

using ats::test::replace_once;

std::string error_of(const std::string& text) {
  const auto r = parse_espec_protocol(text, "p.toml");
  return r ? "(accepted)" : r.error().message;
}

// Air sensor noise of the quiet model below is zero; one decimal on the wire.
constexpr double kWireStepC = 0.05;

TEST(EspecProtocol, TheShippedP300FileLoadsUnverified) {
  const auto p = load_espec_protocol(builtin_protocol_dir() + "/espec-p300.toml");
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p->name, "espec-p300");
  EXPECT_FALSE(p->verified) << "marked verified = false until checked against the manual";
  EXPECT_EQ(p->run_mode, "CONSTANT");
  EXPECT_EQ(p->stop_mode, "STANDBY");
  EXPECT_EQ(p->identity_query, "ROM?");
  EXPECT_EQ(p->setpoint_decimals, 1);
  EXPECT_LT(p->range_min_c, p->range_max_c);
}

TEST(EspecProtocol, ABadFileIsRefusedWithFileLineTableKeyAndWhatWasExpected) {
  const std::string t = p300_text();
  EXPECT_EQ(error_of(t), "(accepted)");
  EXPECT_THAT(error_of(replace_once(t, "stop = \"STANDBY\"", "stop = \"PAUSE\"")),
              ::testing::MatchesRegex("p\\.toml:[0-9]+: modes\\.stop: expected \"STANDBY\" \\| \"OFF\", got \"PAUSE\""));
  EXPECT_THAT(error_of(replace_once(t, "range_max_c = 180.0", "range_max_c = -80.0")),
              HasSubstr("temperature.range_max_c: must be above range_min_c (-70 °C)"));
  EXPECT_THAT(error_of(replace_once(t, "range_max_c = 180.0", "range_max_c = 356.0")),
              HasSubstr("temperature.range_max_c: expected a temperature in °C in -100..200, got 356"));
  EXPECT_THAT(error_of(replace_once(t, "setpoint_decimals = 1", "setpoint_decimals = 4")),
              HasSubstr("temperature.setpoint_decimals: expected an integer in 0..3, got 4"));
  EXPECT_THAT(error_of(replace_once(t, "protocol = \"espec\"", "protocol = \"modbus\"")),
              HasSubstr("controller.protocol: expected \"espec\", got \"modbus\""));
  EXPECT_THAT(error_of(replace_once(t, "\nverified = false", "\n")), HasSubstr("controller.verified: missing"));
  EXPECT_THAT(error_of(replace_once(t, "query = \"ROM?\"", "query = \"ROM\"")), HasSubstr("identity.query: expected a query"));
  EXPECT_THAT(error_of(replace_once(t, "[modes]", "[modes]\nramp = true")), HasSubstr("modes.ramp: unknown key"));
  EXPECT_THAT(error_of(replace_once(t, "[identity]", "[identityy]")), HasSubstr("identityy: unknown key"));
  EXPECT_THAT(error_of(replace_once(t, "model = \"ESPEC P-300\"", "model = \"ESPEC\xff\"")), HasSubstr("p.toml:"));
  // The line is the key's line in the file.
  const std::string bad = replace_once(t, "setpoint_decimals = 1", "setpoint_decimals = \"one\"");
  const auto line = 1 + std::count(bad.begin(), bad.begin() + static_cast<long>(bad.find("setpoint_decimals =")), '\n');
  EXPECT_EQ(error_of(bad), "p.toml:" + std::to_string(line) + ": temperature.setpoint_decimals: expected an integer");
}

TEST(EspecProtocol, AFileThatIsNotARegularFileIsRefused) {
  ats::test::TempDir dir("espec-protocol");
  EXPECT_THAT(load_espec_protocol(dir.path().string()).error().message, HasSubstr("cannot read protocol file"));
  EXPECT_THAT(load_espec_protocol("/dev/zero").error().message, HasSubstr("/dev/zero: cannot read protocol file"));
}

TEST(EspecSimulator, AnswersTheCommandSetOverTheChamberModel) {
  const auto p = load_espec_protocol(builtin_protocol_dir() + "/espec-p300.toml").value();
  ChamberParams params;
  params.air_sensor_noise_c = 0.0;
  params.initial_temp_c = 21.0;
  ChamberModel model(params, 1);
  EspecSimulator sim(p);
  const auto t = parse_temp_reply(sim.answer(model, "TEMP?")).value();
  EXPECT_NEAR(t.pv_c, 21.0, kWireStepC);
  EXPECT_NEAR(t.upper_c, p.range_max_c, kWireStepC);
  EXPECT_NEAR(t.lower_c, p.range_min_c, kWireStepC);
  EXPECT_EQ(sim.answer(model, "TEMP, S30.0"), "OK: TEMP, S30.0");
  EXPECT_NEAR(model.setpoint_c(), 30.0, 1e-9);
  EXPECT_EQ(sim.answer(model, "TEMP,S999"), "NA:DATA OUT OF RANGE");
  EXPECT_NEAR(model.setpoint_c(), 30.0, 1e-9) << "a refused setpoint leaves the held one";
  EXPECT_EQ(sim.answer(model, "MODE, CONSTANT"), "OK: MODE, CONSTANT");
  EXPECT_TRUE(model.running());
  EXPECT_EQ(parse_mon_reply(sim.answer(model, "MON?")).value().mode, "CONSTANT");
  EXPECT_EQ(sim.answer(model, "MODE, OFF"), "OK: MODE, OFF");
  EXPECT_FALSE(model.running());
  EXPECT_EQ(sim.answer(model, "MODE?"), "OFF");
  EXPECT_EQ(sim.answer(model, "ALARM?"), "0");
  model.set_alarm_bits(0x4);
  EXPECT_EQ(sim.answer(model, "ALARM?"), "1,3");
  EXPECT_EQ(parse_mon_reply(sim.answer(model, "MON?")).value().alarm_count, 1);
  EXPECT_EQ(sim.answer(model, "HUMI?"), "NA:COMMAND ERR");
  EXPECT_THAT(sim.answer(model, "ROM?"), HasSubstr("P-300"));
}

}  // namespace espec_protocol_test
