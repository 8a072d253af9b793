// fit_samples_test.cpp — the fit's reader: unit conversion, axes, temperatures, run/device lists.
#include "ats/db/fit_samples.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/sample_writer.hpp"
#include "ats/db/statement.hpp"
#include "store_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ats::db {
namespace {

// Conversions are one multiply/divide of doubles and one cos/sin: a few ulps.
constexpr double kArithmeticTol = 1e-12;
constexpr double kLoadOhm = 1000.0;

class FitSamples : public testing::StoreFixture {
 protected:
  void fill() override {
    dev_a_ = upsert_device(db(), {"SN-A", "QA", "L1"}).value();
    dev_b_ = upsert_device(db(), {"SN-B", "QA", "L1"}).value();
    NewRun nr;
    nr.started_at_utc = "2026-12-01T08:00:00.000Z";
    run_ = create_run(db(), nr).value().id;
    ASSERT_TRUE(add_run_device(db(), {run_, dev_b_, 1, 101, kLoadOhm}));
    ASSERT_TRUE(add_run_device(db(), {run_, dev_a_, 2, 103, kLoadOhm}));
  }

  // Station-style rows: volts, angle, no stored axes. Devices alternate a, b.
  void write_station_rows(int n) {
    auto w = SampleWriter::open(db().path());
    ASSERT_TRUE(w) << w.error().message;
    for (int i = 0; i < n; ++i) {
      Sample s;
      s.run_id = run_;
      s.seq = i;
      s.device_id = i % 2 == 0 ? dev_a_ : dev_b_;
      s.time_s = 10.0 * (i / 2);
      s.cycle = 0;
      s.segment = i / 10;
      s.fixture_temp_c = 20.0 + 0.1 * i;
      if (s.device_id == dev_a_) s.dut_temp_c = 21.0 + 0.1 * i;
      s.position_deg = (i / 2) % 2 == 0 ? 0.0 : 180.0;
      s.raw_value = 1.3 + 1e-3 * i;  // V
      s.raw_unit = "V";
      w.value()->push(s);
    }
    ASSERT_TRUE(w.value()->close());
  }

  RowId dev_a_ = 0, dev_b_ = 0, run_ = 0;
};

TEST_F(FitSamples, StationVoltsBecomeMilliampsThroughTheLoadResistorAndAnglesBecomeAxes) {
  write_station_rows(8);
  auto got = read_device_fit_samples(db(), run_, dev_a_);
  ASSERT_TRUE(got) << got.error().message;
  const auto& s = got.value().samples;
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(got.value().output_unit, "mA");
  // seq 2 is device a's second reading, at 180°: a_i = −1 g.
  EXPECT_NEAR(s[1].output, (1.3 + 2e-3) / kLoadOhm * 1000.0, kArithmeticTol);
  EXPECT_NEAR(s[0].input_g, 1.0, kArithmeticTol);
  EXPECT_NEAR(s[1].input_g, -1.0, kArithmeticTol);
  EXPECT_NEAR(s[1].pendulous_g, 0.0, kArithmeticTol);
  EXPECT_EQ(s[1].output_axis_g, 0.0);
  EXPECT_NEAR(s[1].case_temp_c, 20.2, kArithmeticTol);
  ASSERT_TRUE(s[1].dut_temp_c.has_value());
  EXPECT_NEAR(*s[1].dut_temp_c, 21.2, kArithmeticTol);
  EXPECT_EQ(s[1].time_s, 10.0);
}

TEST_F(FitSamples, OneScanOfTheRunGivesEveryRegisteredDeviceItsOwnSamples) {
  write_station_rows(10);
  auto got = read_run_fit_samples(db(), run_);
  ASSERT_TRUE(got) << got.error().message;
  ASSERT_EQ(got.value().size(), 2u);
  EXPECT_EQ(got.value().at(dev_a_).samples.size(), 5u);
  EXPECT_EQ(got.value().at(dev_b_).samples.size(), 5u);
  EXPECT_FALSE(got.value().at(dev_b_).samples[0].dut_temp_c.has_value());
}

TEST_F(FitSamples, StoredAxisComponentsAndMilliampsOfAnImportAreUsedAsTheyAre) {
  ASSERT_TRUE(db().exec(
      "INSERT INTO samples(run_id, seq, device_id, time_s, fixture_temp_c, position_deg, raw_value, raw_unit, "
      "input_g, pendulous_g, output_axis_g) VALUES (" +
      std::to_string(run_) + ", 0, " + std::to_string(dev_a_) + ", 0.0, 25.0, 0.0, 0.65, 'mA', 0.5, 0.8660254, 0.01)"));
  auto got = read_device_fit_samples(db(), run_, dev_a_);
  ASSERT_TRUE(got) << got.error().message;
  ASSERT_EQ(got.value().samples.size(), 1u);
  const auto& s = got.value().samples[0];
  EXPECT_EQ(s.output, 0.65);
  EXPECT_EQ(s.input_g, 0.5);
  EXPECT_EQ(s.pendulous_g, 0.8660254);
  EXPECT_EQ(s.output_axis_g, 0.01);
}

TEST_F(FitSamples, AVoltReadingWithoutALoadResistorIsRefusedNamingRunDeviceAndSeq) {
  ASSERT_TRUE(add_run_device(db(), {run_, dev_a_, 2, 103, std::nullopt}));
  ASSERT_TRUE(db().exec("UPDATE run_devices SET load_ohm = NULL WHERE device_id = " + std::to_string(dev_a_)));
  write_station_rows(2);
  auto got = read_device_fit_samples(db(), run_, dev_a_);
  ASSERT_FALSE(got);
  EXPECT_EQ(got.error().code, ErrorCode::invalid_argument);
  EXPECT_NE(got.error().message.find("run " + std::to_string(run_)), std::string::npos) << got.error().message;
  EXPECT_NE(got.error().message.find("seq 0"), std::string::npos) << got.error().message;
  EXPECT_NE(got.error().message.find("load_ohm"), std::string::npos) << got.error().message;
}

TEST_F(FitSamples, AnUnknownRawUnitIsRefusedNamingTheUnit) {
  ASSERT_TRUE(db().exec("INSERT INTO samples(run_id, seq, device_id, time_s, fixture_temp_c, position_deg, "
                        "raw_value, raw_unit) VALUES (" +
                        std::to_string(run_) + ", 0, " + std::to_string(dev_a_) + ", 0, 25, 0, 1, 'furlong')"));
  auto got = read_device_fit_samples(db(), run_, dev_a_);
  ASSERT_FALSE(got);
  EXPECT_NE(got.error().message.find("'furlong'"), std::string::npos) << got.error().message;
}

TEST_F(FitSamples, ASampleWithNoTemperatureAtAllIsSkippedAndCounted) {
  ASSERT_TRUE(db().exec("INSERT INTO samples(run_id, seq, device_id, time_s, position_deg, raw_value, raw_unit) "
                        "VALUES (" + std::to_string(run_) + ", 0, " + std::to_string(dev_a_) + ", 0, 0, 1.3, 'V')"));
  auto got = read_device_fit_samples(db(), run_, dev_a_);
  ASSERT_TRUE(got) << got.error().message;
  EXPECT_TRUE(got.value().samples.empty());
  EXPECT_EQ(got.value().skipped_no_temperature, 1);
}

TEST_F(FitSamples, ADeviceNotInTheRunAndAnUnknownRunAreNotFound) {
  const RowId other = upsert_device(db(), {"SN-C", "QA", "L1"}).value();
  auto dev = read_device_fit_samples(db(), run_, other);
  ASSERT_FALSE(dev);
  EXPECT_EQ(dev.error().code, ErrorCode::not_found);
  auto run = read_run_fit_samples(db(), run_ + 100);
  ASSERT_FALSE(run);
  EXPECT_EQ(run.error().code, ErrorCode::not_found);
}

TEST_F(FitSamples, RunsOfADeviceComeOldestFirstWithTheDeviceSampleCount) {
  write_station_rows(6);
  NewRun nr;
  nr.started_at_utc = "2026-11-01T08:00:00.000Z";  // earlier than run_
  const RowId earlier = create_run(db(), nr).value().id;
  ASSERT_TRUE(add_run_device(db(), {earlier, dev_a_, 1, 101, kLoadOhm}));
  ASSERT_TRUE(set_run_status(db(), run_, RunStatus::completed));
  auto runs = fit_runs_of_device(db(), dev_a_);
  ASSERT_TRUE(runs) << runs.error().message;
  ASSERT_EQ(runs.value().size(), 2u);
  EXPECT_EQ(runs.value()[0].run_id, earlier);
  EXPECT_EQ(runs.value()[0].sample_count, 0);
  EXPECT_EQ(runs.value()[1].run_id, run_);
  EXPECT_EQ(runs.value()[1].sample_count, 3);
  EXPECT_EQ(runs.value()[1].status, RunStatus::completed);
  EXPECT_EQ(runs.value()[1].source, "station");
}

TEST_F(FitSamples, DevicesOfARunComeInSlotOrderWithSerialAndLoad) {
  auto devs = fit_devices_of_run(db(), run_);
  ASSERT_TRUE(devs) << devs.error().message;
  ASSERT_EQ(devs.value().size(), 2u);
  EXPECT_EQ(devs.value()[0].serial, "SN-B");  // slot 1
  EXPECT_EQ(devs.value()[1].serial, "SN-A");  // slot 2
  EXPECT_EQ(devs.value()[1].load_ohm, std::optional<double>(kLoadOhm));
}

}  // namespace
}  // namespace ats::db
