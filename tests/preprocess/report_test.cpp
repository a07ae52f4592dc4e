// The JSON that hoi-preprocess prints: progress lines (read back with the daemon's message,
// hoi.v1.PreprocessProgress) and the reports (read back with their hoi.v1 messages).
#include "preprocess/report.h"

#include <gmock/gmock.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "hoi/v1/admin.pb.h"
#include "hoi/v1/preprocess.pb.h"
#include "preprocess/progress.h"

namespace hoi::pre {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

template <typename Message>
Message parse(const std::string& json) {
  Message m;
  const auto status = google::protobuf::util::JsonStringToMessage(json, &m);
  EXPECT_TRUE(status.ok()) << status.ToString() << "\n" << json;
  return m;
}

TEST(ProgressJsonLine, HasTheThreeFieldsOfAnEventAndParsesAsTheDaemonReadsIt) {
  const std::string line = progress_json_line("clean_source", 0.123456, "shrink \"step\" 3\n");
  EXPECT_EQ(line.find('\n'), std::string::npos) << line;  // one line: the newline is escaped
  EXPECT_EQ(line, R"({"stage":"clean_source","fraction":0.1235,"message":"shrink \"step\" 3\n"})");
  const auto ev = parse<hoi::v1::PreprocessProgress>(line);
  EXPECT_EQ(ev.stage(), "clean_source");
  EXPECT_DOUBLE_EQ(ev.fraction(), 0.1235);
  EXPECT_EQ(ev.message(), "shrink \"step\" 3\n");
  EXPECT_FALSE(ev.has_exit_code());
}

TEST(ProgressJsonLine, ZeroIsPrintedOutOfRangeIsClampedNonFiniteIsZero) {
  EXPECT_THAT(progress_json_line("import", 0.0, ""), HasSubstr(R"("fraction":0,)"));
  EXPECT_THAT(progress_json_line("import", 1.7, ""), HasSubstr(R"("fraction":1,)"));
  EXPECT_THAT(progress_json_line("import", -0.5, ""), HasSubstr(R"("fraction":0,)"));
  EXPECT_THAT(progress_json_line("import", std::numeric_limits<double>::quiet_NaN(), ""),
              HasSubstr(R"("fraction":0,)"));
}

TEST(ProgressJsonLine, InvalidUtf8InAMessageStillGivesAValidLine) {
  const std::string line = progress_json_line("import", 0.5, "reading caf\xe9.obj");
  EXPECT_EQ(parse<hoi::v1::PreprocessProgress>(line).message(), "reading caf?.obj");
}

TEST(ProgressPrinter, DoneAndErrorLinesCarryOnlyTheirFields) {
  ProgressPrinter printer(ProgressMode::kJson);
  ::testing::internal::CaptureStdout();
  printer.done("wrote a.hoimap", {.out = "a.hoimap",
                                  .fold_free = false,
                                  .tets = 1200,
                                  .inverted_tets = 0,
                                  .seconds = 12.34567});
  printer.error("bad spec", "spec", 2);
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string done = out.substr(0, out.find('\n'));
  const std::string error = out.substr(out.find('\n') + 1);
  EXPECT_EQ(
      done,
      R"({"stage":"done","fraction":1,"message":"wrote a.hoimap","out":"a.hoimap","fold_free":false,)"
      R"("tets":1200,"inverted_tets":0,"seconds":12.346})");
  EXPECT_EQ(
      error,
      "{\"stage\":\"error\",\"message\":\"bad spec\",\"failed_stage\":\"spec\",\"exit_code\":2}\n");
  const auto ev = parse<hoi::v1::PreprocessProgress>(error);
  EXPECT_EQ(ev.failed_stage(), "spec");
  EXPECT_EQ(ev.exit_code(), 2);
  EXPECT_FALSE(ev.has_fraction());
}

TEST(ProgressPrinter, NoneModePrintsNothing) {
  ProgressPrinter printer(ProgressMode::kNone);
  ::testing::internal::CaptureStdout();
  printer.event("import", 0.5, "x");
  printer.done("wrote a.hoimap", {});
  printer.error("x", "import", 1);
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "");
}

TEST(PairReportJson, AFailureBeforeTheMapHasTheErrorAndNoLaterStage) {
  PairSpec spec;
  spec.spec_path = "specs/pair.yaml";
  PairSummary summary;
  summary.failed_stage = "clean_target";
  summary.source.mesh = "src\xff.obj";
  summary.source.cleaned = true;
  summary.source.clean.shrink.mean_offset_m = std::numeric_limits<double>::infinity();
  const std::string json = pair_report_json(spec, summary, invalid_argument("no genus-0 surface"));
  EXPECT_THAT(json, HasSubstr("\"ok\": false"));
  EXPECT_THAT(json, Not(HasSubstr("\"map\"")));
  EXPECT_THAT(json, Not(HasSubstr("\"correspond\"")));
  EXPECT_THAT(json, Not(HasSubstr("\"unfixable_inverted_tets\"")));
  const auto r = parse<hoi::v1::PairReport>(json);
  EXPECT_EQ(r.error(), "no genus-0 surface");
  EXPECT_EQ(r.failed_stage(), "clean_target");
  EXPECT_EQ(r.source().mesh(), "src?.obj");
  EXPECT_TRUE(r.source().has_clean());
  EXPECT_EQ(r.source().clean().mean_offset_m(), 0.0);  // a JSON number is finite
  EXPECT_FALSE(r.target().has_clean());
  EXPECT_EQ(r.source().extent_m_size(), 3);
}

TEST(PairReportJson, ABuiltMapHasEveryBlockWithTheDaemonsSpacing) {
  PairSpec spec;
  PairSummary summary;
  summary.corresponded = true;
  summary.correspond.mean_residual_m = 0.002;
  summary.map_built = true;
  summary.map_stats.tets = 5000;
  summary.fold_free_stage.steiner_splits = 7;
  summary.intermediate_files = {"inter/I1.obj"};
  const std::string json = pair_report_json(spec, summary, Status{});
  // The daemon's tests and scripts look for this text in the report as it is stored.
  EXPECT_THAT(json, HasSubstr("\"fold_free\": true"));
  EXPECT_EQ(json.back(), '\n');
  const auto r = parse<hoi::v1::PairReport>(json);
  EXPECT_TRUE(r.ok());
  EXPECT_FALSE(r.has_error());
  EXPECT_EQ(r.correspond().alignment(), "bbox");
  EXPECT_FALSE(r.correspond().has_revolution_crossing_pairs());
  EXPECT_FALSE(r.correspond().has_landmarks());
  EXPECT_DOUBLE_EQ(r.correspond().mean_residual_m(), 0.002);
  EXPECT_EQ(r.map().tets(), 5000u);
  EXPECT_EQ(r.fold_free_stage().steiner_splits(), 7);
  EXPECT_TRUE(r.has_unfixable_inverted_tets());
  ASSERT_EQ(r.intermediate_files_size(), 1);
}

TEST(CorrespondReportJson, CountsTheLandmarks) {
  CorrespondSummary summary;
  summary.flipped_triangles = 2;
  const auto r = parse<hoi::v1::CorrespondReport>(correspond_report_json(summary, 3));
  EXPECT_EQ(r.landmarks(), 3u);
  EXPECT_EQ(r.flipped_triangles(), 2);
  EXPECT_FALSE(r.rigid_icp().ran());
}

}  // namespace
}  // namespace hoi::pre
