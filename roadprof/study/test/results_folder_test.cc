// The results folder through the real binary: roadprof replaces a folder
// only if it holds the marker it writes (.roadprof-results), and never
// deletes anything it did not write.
#include "roadprof/study/results_folder.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "roadprof/testing/cli.h"

namespace roadprof::study {
namespace {

using roadprof::testing::Exists;
using roadprof::testing::RunCli;
using roadprof::testing::Slurp;
using roadprof::testing::TempDir;
namespace fs = std::filesystem;

using roadprof::testing::Has;

// `mkdir -p proj/src; touch proj/table3.csv proj/study.toml; echo code >
// proj/src/main.c; roadprof reproduce --quick --out proj` once deleted
// proj/src: the two file names were taken for a results folder.
TEST(ResultsFolderTest, AProjectWithResultsLikeNamesIsNeverReplaced) {
  TempDir dir;
  const std::string proj = dir.File("proj");
  fs::create_directories(proj + "/src");
  dir.Write("proj/table3.csv", "");
  dir.Write("proj/study.toml", "");
  dir.Write("proj/src/main.c", "code\n");
  for (const char* study : {"--quick", "--study"}) {
    std::vector<std::string> args = {"reproduce", study};
    if (std::string(study) == "--study")
      args.push_back(std::string(ROADPROF_DATA_DIR) + "/studies/field.toml");
    args.insert(args.end(), {"--quiet", "--no-figures", "--out", proj});
    const auto r = RunCli(args);
    EXPECT_EQ(r.exit_code, 2) << study << ": " << r.err;
    // Why, and what to do.
    EXPECT_TRUE(Has(r.err, "field '--out'")) << r.err;
    EXPECT_TRUE(Has(r.err, "no .roadprof-results marker")) << r.err;
    EXPECT_TRUE(Has(r.err, "roadprof older than the marker")) << r.err;
    EXPECT_TRUE(Has(r.err, "remove it yourself (rm -r " + proj + ")")) << r.err;
    EXPECT_TRUE(Has(r.err, "choose another folder")) << r.err;
    EXPECT_EQ(Slurp(proj + "/src/main.c"), "code\n");
    EXPECT_TRUE(Exists(proj + "/table3.csv"));
    std::vector<std::string> left = dir.List();
    EXPECT_EQ(left, std::vector<std::string>{"proj"}) << "no lock or temporary left";
  }
}

// A marker of a newer format, or one that is not a results marker, is not
// taken as one; a marker file of another kind (a job's) neither.
TEST(ResultsFolderTest, AForeignOrNewerMarkerIsRefused) {
  TempDir dir;
  const std::string out = dir.File("out");
  fs::create_directories(out);
  dir.Write("out/data.csv", "precious\n");
  for (const std::string& marker :
       {std::string("roadprof results 2\n"), std::string("roadprof job 1\n"), std::string("x\n")}) {
    dir.Write("out/.roadprof-results", marker);
    const auto r = RunCli({"reproduce", "--quick", "--quiet", "--no-figures", "--out", out});
    EXPECT_EQ(r.exit_code, 2) << marker << r.err;
    EXPECT_TRUE(Has(r.err, marker[9] == 'r' ? "written by another roadprof" : "not a roadprof"))
        << marker << r.err;
    EXPECT_EQ(Slurp(out + "/data.csv"), "precious\n");
  }
}

// A job folder (OUT.jobs/NAME) that holds a user's files is not replaced
// by the job's output either.
TEST(ResultsFolderTest, AJobFolderWithOtherFilesIsNeverReplaced) {
  TempDir dir;
  fs::create_directories(dir.File("out.jobs/default_1"));
  dir.Write("out.jobs/default_1/notes.txt", "mine\n");
  dir.Write("out.jobs/default_1/job.json", "{}\n");
  const auto r =
      RunCli({"reproduce", "--quick", "--quiet", "--only", "default_1", "--out", dir.File("out")});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "out.jobs/default_1' exists and is not the output of a roadprof job"))
      << r.err;
  EXPECT_EQ(Slurp(dir.File("out.jobs/default_1/notes.txt")), "mine\n");
  EXPECT_EQ(Slurp(dir.File("out.jobs/default_1/job.json")), "{}\n");
}

}  // namespace
}  // namespace roadprof::study
