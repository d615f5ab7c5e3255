// comms.csv: exactly the columns of issue 5, t_rx empty when not delivered, node names, and
// the shortest round-trip numbers of the run recorder; rows in the order fates are settled.
#include "shoal/comms/comms_csv.hpp"

#include <gtest/gtest.h>

#include "channel_harness.hpp"
#include "shoal/common/run_recorder.hpp"
#include "test_support.hpp"

namespace shoal::comms {
namespace {

using test::ChannelDriver;
using test::frame;
using test::kRosv;
using test::kV0;
using test::kV1;
using test::scenario;

class CommsCsvTest : public shoal::test::ShoalTest {
 protected:
  shoal::test::TempDir dir_;
};

TEST_F(CommsCsvTest, RowsOfAChannelRun) {
  ChannelDriver driver(scenario("comms: {profile: nanomodem_640, range_limit_m: 200}\n"));
  driver.place(kRosv, {0, 0, 0});
  driver.place(kV0, {150, 0, 0});
  driver.place(kV1, {0, 300, 0});
  driver.place(test::kV2, {0, 0, 100});
  driver.place(test::kV3, {0, 0, -100});
  driver.tick();
  driver.tick({frame(kRosv, 3, 32)});
  driver.run_until(50);
  {
    RunRecorder recorder(dir_.path());
    CsvTable& table = recorder.table("comms", comms_csv_columns());
    for (const FrameRecord& r : driver.records()) write_comms_row(table, r);
  }
  EXPECT_EQ(shoal::test::read_file(dir_.path() / "comms.csv"),
            "t_tx,t_rx,src,dst,seq,bytes,range_m,fate,cause\n"
            // settled when it went on air
            "0.02,,rosv,v1,3,32,300,out_of_range,beyond range_limit_m 200\n"
            // 0.02 + 0.4 s air + 100 m / 1500 m/s, settled at tick 25
            "0.02,0.4866666666666667,rosv,v2,3,32,100,delivered,\n"
            "0.02,0.4866666666666667,rosv,v3,3,32,100,delivered,\n"
            // 150 m: at tick 26
            "0.02,0.52,rosv,v0,3,32,150,delivered,\n");
}

}  // namespace
}  // namespace shoal::comms
