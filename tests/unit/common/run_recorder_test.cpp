// Run records: exact bytes, flushing every simulated second, and the manifest's lifecycle.
#include "shoal/common/run_recorder.hpp"

#include <gtest/gtest.h>

#include "shoal/common/run_folder.hpp"
#include "test_support.hpp"

namespace shoal {
namespace {

class RunRecorderTest : public test::ShoalTest {
 protected:
  test::TempDir dir_;
};

TEST_F(RunRecorderTest, WritesHeaderAndShortestRoundTripNumbers) {
  {
    RunRecorder recorder(dir_.path());
    auto& t = recorder.table("truth", {"k", "t", "name", "flag"});
    t.row(uint32_t{3}, 0.1, "v1", true);
    t.row(-2, 1e-300, std::string("x"), false);
  }
  EXPECT_EQ(test::read_file(dir_.path() / "truth.csv"), "k,t,name,flag\n3,0.1,v1,1\n-2,1e-300,x,0\n");
}

TEST_F(RunRecorderTest, FreeTextWithCommasOrQuotesIsQuoted) {
  {
    RunRecorder recorder(dir_.path());
    auto& t = recorder.table("faults", {"k", "description"});
    t.row(1, "v2 exited; zero thrust, joints held");
    t.row(2, std::string("a \"quoted\" word"));
    CsvRow row;
    row.add(3).add("plain").empty();
    recorder.table("cells", {"a", "b", "c"}).row_cells(row.cells());
  }
  EXPECT_EQ(test::read_file(dir_.path() / "faults.csv"),
            "k,description\n1,\"v2 exited; zero thrust, joints held\"\n2,\"a \"\"quoted\"\" word\"\n");
  EXPECT_EQ(test::read_file(dir_.path() / "cells.csv"), "a,b,c\n3,plain,\n");
}

TEST_F(RunRecorderTest, RowOfTheWrongWidthIsRefused) {
  RunRecorder recorder(dir_.path());
  auto& t = recorder.table("a", {"x", "y"});
  EXPECT_THROW(t.row(1), std::invalid_argument);
  EXPECT_THROW(recorder.table("a", {"x"}), std::invalid_argument);
}

TEST_F(RunRecorderTest, FlushesEverySimulatedSecond) {
  RunRecorder recorder(dir_.path());
  auto& t = recorder.table("series", {"t"});
  recorder.on_time(0.0);
  t.row(0.5);
  recorder.on_time(0.5);  // same second: may stay buffered
  t.row(1.0);
  recorder.on_time(1.0);  // a new second: everything so far is on disk
  EXPECT_EQ(test::read_file(dir_.path() / "series.csv"), "t\n0.5\n1\n");
}

TEST_F(RunRecorderTest, ManifestSaysFinishedOnlyAtTheEnd) {
  auto folder = RunFolder::create(dir_.path(), "paper", 42, {"shoal", "run"});
  auto reopened = RunFolder::open(folder.path());
  EXPECT_EQ(reopened.manifest()["finished"], false);
  EXPECT_EQ(reopened.manifest()["seed"], 42);
  folder.manifest()["domain_id"] = 9;
  folder.mark_finished(true);
  reopened = RunFolder::open(folder.path());
  EXPECT_EQ(reopened.manifest()["finished"], true);
  EXPECT_EQ(reopened.manifest()["domain_id"], 9);
  // A second folder in the same second gets its own name.
  auto second = RunFolder::create(dir_.path(), "paper", 42, {});
  EXPECT_NE(second.path(), folder.path());
}

TEST_F(RunRecorderTest, OpeningSomethingElseIsAClearError) {
  EXPECT_THROW(RunFolder::open(dir_.path()), std::runtime_error);
  dir_.write("manifest.json", "{ not json");
  EXPECT_THROW(RunFolder::open(dir_.path()), std::runtime_error);
}

}  // namespace
}  // namespace shoal
