// plan_espec_test.cpp — an ESPEC chamber in a plan: [chamber] protocol names a
// protocol file (read with the driver's reader), transport "serial" or "tcp";
// the Modbus keys are refused with the field and why.
#include "ats/station/plan/plan.hpp"
#include "ats/station/plan/plan_json.hpp"

#include "ats/test/files.hpp"
#include "ats/test/text_edit.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace plan_espec_test {

using namespace ats::station;
using ::testing::HasSubstr;

std::string espec_plan() { return ats::test::read_file(ats::test::fixture("fixtures/plans/espec-short.toml")); }

using ats::test::replace_once;

std::string errors_of(const std::string& text) {
  const auto r = load_plan_text(text, ats::test::fixture("fixtures/plans/p.toml"));
  std::string out;
  for (const auto& e : r.errors) out += format_plan_error(e) + "\n";
  return r.ok() ? "(accepted)" : out;
}

TEST(PlanEspec, TheShippedEspecPlanNamesTheProtocolFileAndASerialLine) {
  const auto r = load_plan_text(espec_plan(), ats::test::fixture("fixtures/plans/espec-short.toml"));
  ASSERT_TRUE(r.ok()) << errors_of(espec_plan());
  const ChamberLink& c = r.plan->chamber;
  EXPECT_TRUE(c.is_espec());
  EXPECT_EQ(c.protocol_name, "espec-p300");
  EXPECT_EQ(c.protocol_file.filename(), "espec-p300.toml");
  ASSERT_TRUE(std::holds_alternative<RtuEndpoint>(c.transport));
  EXPECT_EQ(std::get<RtuEndpoint>(c.transport).baud, 9600);
  EXPECT_TRUE(c.register_map_name.empty());
  const auto j = plan_to_json(*r.plan);
  EXPECT_EQ(j.at("chamber").at("protocol"), "espec-p300");
  EXPECT_EQ(j.at("chamber").at("transport"), "serial");
  EXPECT_FALSE(j.at("chamber").contains("register_map"));
}

/// The shipped ESPEC plan with `from` replaced by `to`, and a piece of the error it must give.
struct RefusedEdit {
  std::string from, to, error;
};

TEST(PlanEspec, ModbusKeysAndTransportsAreRefusedWithTheFieldAndWhy) {
  const std::string t = espec_plan();
  for (const RefusedEdit& e : std::vector<RefusedEdit>{
           {"transport = \"serial\"", "transport = \"rtu\"",
            "chamber.transport: expected one of \"tcp\", \"serial\", got \"rtu\""},
           {"baud = 9600", "baud = 9600\nunit_id = 1", "chamber.unit_id: applies only to Modbus chambers (a register_map)"},
           {"baud = 9600", "baud = 9600\nregister_map = \"watlow-f4t\"", "chamber.register_map: applies only to Modbus chambers"},
           {"protocol = \"espec-p300\"", "protocol = \"espec-p999\"", "chamber.protocol: protocol file not found:"},
       }) {
    SCOPED_TRACE("'" + e.from + "' -> '" + e.to + "'");
    EXPECT_THAT(errors_of(replace_once(t, e.from, e.to)), HasSubstr(e.error));
  }
  const std::string tcp = replace_once(replace_once(t, "transport = \"serial\"", "transport = \"tcp\"\nhost = \"10.0.0.7\"\nport = 5000"),
                                 "device = \"/tmp/ats-rig-espec/chamber\"\nbaud = 9600\n", "");
  EXPECT_EQ(errors_of(tcp), "(accepted)");
  EXPECT_THAT(errors_of(replace_once(tcp, "port = 5000", "port = 5000\nbaud = 9600")),
              HasSubstr("chamber.baud: applies only to transport = \"serial\""));
}

TEST(PlanEspec, AnInvalidProtocolFileIsReportedAtTheProtocolKey) {
  const auto r = load_plan_text(replace_once(espec_plan(), "protocol = \"espec-p300\"", "protocol = \"../rig/chamber.toml\""),
                                ats::test::fixture("fixtures/plans/p.toml"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.errors[0].key, "chamber.protocol");
  EXPECT_THAT(r.errors[0].message, HasSubstr("protocol file is not valid:"));
}

}  // namespace plan_espec_test
