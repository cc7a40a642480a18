// A command's outputs through the binary: every output path is checked
// before anything is written, and the outputs are committed together or not
// at all (io/atomic_file.h, OutputSet); temporaries cannot be redirected by
// planted links; summaries leave a data stream on stdout clean; stdout that
// cannot be written fails the run.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "roadprof/testing/cli.h"

namespace roadprof::cli {
namespace {

using testing::CliResult;
using testing::RunCli;
using testing::ShellQuote;
using testing::Slurp;
using testing::TempDir;

// Runs a shell command line (for redirections RunCli cannot make) with
// stdout and stderr captured unless the line redirects them itself.
CliResult RunShell(const std::string& line) {
  TempDir io;
  const std::string cmd = "(" + line + ") 2>" + ShellQuote(io.File("err"));
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  r.err = Slurp(io.File("err"));
  return r;
}

const std::string kCli = ShellQuote(ROADPROF_CLI);
const std::string kPrecious = "PRECIOUS\n";

// A short run with x_m (for estimate --iri-out) and its road, made once.
class OutputsCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    road_ = dir_->File("road.csv");
    run_ = dir_->File("run.csv");
    ASSERT_EQ(RunCli({"road", "--class", "C", "--length", "320", "--seed", "4", "--out", road_})
                  .exit_code,
              0);
    ASSERT_EQ(RunCli({"simulate", "--road", road_, "--speed", "20", "--out", run_}).exit_code, 0);
  }
  static void TearDownTestSuite() { delete dir_; }

  static std::vector<std::string> Estimate(const std::string& out, const std::string& iri_out) {
    return {"estimate", "--method", "kalman", "--data", run_, "--out", out, "--iri-out", iri_out};
  }

  static TempDir* dir_;
  static std::string road_, run_;
};
TempDir* OutputsCliTest::dir_ = nullptr;
std::string OutputsCliTest::road_, OutputsCliTest::run_;

// Every bad --iri-out (and bad --out) is refused before anything is written:
// an existing --out file keeps its content, and no file appears.
TEST_F(OutputsCliTest, ABadOutputPathReplacesNoOtherOutput) {
  TempDir d;
  ::mkdir(d.File("folder").c_str(), 0755);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"/dev/full", "not a regular file"},
      {d.File("folder"), "directory"},
      {d.File("missing/iri.csv"), "does not exist"},
      {d.File("a\nb.csv"), "control character"},
      {d.File("tab\there.csv"), "control character"},
  };
  for (const auto& [path, why] : bad) {
    for (const bool bad_is_iri : {true, false}) {
      const std::string keep = d.Write("keep.csv", kPrecious);
      const CliResult r = RunCli(bad_is_iri ? Estimate(keep, path) : Estimate(path, keep));
      EXPECT_EQ(r.exit_code, 2) << path << "\n" << r.err;
      EXPECT_NE(r.err.find(bad_is_iri ? "--iri-out" : "--out"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find(why), std::string::npos) << r.err;
      EXPECT_EQ(Slurp(keep), kPrecious) << path;
      EXPECT_EQ(d.List().size(), 2u) << path << ": only keep.csv and folder/";
    }
  }
}

// A folder that cannot be written (not testable as root, who may write any).
TEST_F(OutputsCliTest, AnUnwritableFolderIsRefusedFirst) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes into read-only folders";
  TempDir d;
  const std::string ro = d.File("ro");
  ::mkdir(ro.c_str(), 0555);
  const std::string keep = d.Write("keep.csv", kPrecious);
  const CliResult r = RunCli(Estimate(keep, ro + "/iri.csv"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--iri-out"), std::string::npos) << r.err;
  EXPECT_EQ(Slurp(keep), kPrecious);
}

// Two outputs to one file, however it is spelt, are refused naming both
// options, and nothing is written.
TEST_F(OutputsCliTest, TwoOutputsToOneFileAreRefusedNamingBoth) {
  TempDir d;
  const std::string e = d.File("e.csv");
  ::mkdir(d.File("sub").c_str(), 0755);
  std::filesystem::create_symlink(e, d.File("link.csv"));
  for (const std::string& other : {e, d.File("sub/../e.csv"), d.File("link.csv")}) {
    const CliResult r = RunCli(Estimate(e, other));
    EXPECT_EQ(r.exit_code, 2) << other << "\n" << r.err;
    EXPECT_NE(r.err.find("--out and --iri-out name the same file"), std::string::npos) << r.err;
    EXPECT_FALSE(testing::Exists(e)) << other;
  }
  // A hard link to an existing file is the same file too.
  const std::string keep = d.Write("keep.csv", kPrecious);
  ASSERT_EQ(::link(keep.c_str(), d.File("hard.csv").c_str()), 0);
  const CliResult h = RunCli(Estimate(keep, d.File("hard.csv")));
  EXPECT_EQ(h.exit_code, 2) << h.err;
  EXPECT_NE(h.err.find("name the same file"), std::string::npos) << h.err;
  EXPECT_EQ(Slurp(keep), kPrecious);

  for (const auto& [a, b] : {std::pair<std::string, std::string>{"-", "-"}, {"/dev/stdout", "-"}}) {
    const CliResult r = RunCli(Estimate(a, b));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("--out and --iri-out both name standard output"), std::string::npos)
        << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out.substr(0, 200);
  }

  const std::string p = d.File("p.png");
  const CliResult r = RunCli({"psd", "--in", road_, "--out", p, "--plot", p});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--out and --plot name the same file"), std::string::npos) << r.err;
  EXPECT_FALSE(testing::Exists(p));
}

// Both outputs are written when both are good (the transaction commits).
TEST_F(OutputsCliTest, GoodOutputsAreAllWritten) {
  TempDir d;
  const std::string keep = d.Write("keep.csv", kPrecious);
  const CliResult r = RunCli(Estimate(keep, d.File("iri.csv")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Slurp(keep).rfind("# roadprof estimate", 0), 0u) << Slurp(keep).substr(0, 100);
  EXPECT_NE(Slurp(d.File("iri.csv")).find("iri"), std::string::npos);
  EXPECT_EQ(d.List().size(), 2u) << "no temporary left";
}

// The estimate on stdout cannot be written (a full disk): the run fails and
// the other output, staged, does not replace the existing file.
TEST_F(OutputsCliTest, StdoutThatCannotBeWrittenFailsAndReplacesNothing) {
  TempDir d;
  const std::string keep = d.Write("keep.csv", kPrecious);
  std::string line = kCli;
  for (const std::string& a : Estimate("-", keep)) line += " " + ShellQuote(a);
  const CliResult r = RunShell(line + " >/dev/full");
  EXPECT_NE(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("standard output"), std::string::npos) << r.err;
  EXPECT_EQ(Slurp(keep), kPrecious);
  EXPECT_EQ(d.List().size(), 1u) << "no temporary left";

  // Any command's data or summary on stdout: the exit code says it was lost.
  for (const std::string args : {"reproduce --print-study", "vehicle", "road --class C --out -"}) {
    const CliResult s = RunShell(kCli + " " + args + " >/dev/full");
    EXPECT_NE(s.exit_code, 0) << args;
    EXPECT_NE(s.err.find("cannot write to standard output"), std::string::npos) << s.err;
  }
}

// The temporaries of older versions had predictable names (NAME.tmp.PID,
// NAME.tmpPID.png). A link planted at them, for the very PID the command
// gets (a shell exec keeps its PID), is never followed.
TEST_F(OutputsCliTest, APlantedLinkAtAPredictableTemporaryNameIsNotFollowed) {
  TempDir d;
  const std::string victim = d.Write("victim.txt", "VICTIM\n");
  const std::string out = d.File("r.csv");
  const CliResult r = RunShell(
      "cd " + ShellQuote(d.path()) + " && sh -c " +
      ShellQuote("ln -s victim.txt r.csv.tmp.$$ && ln -s victim.txt .r.csv.tmp.$$ && exec " + kCli +
                 " road --class C --length 50 --out r.csv >/dev/null"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Slurp(victim), "VICTIM\n");
  EXPECT_EQ(Slurp(out).rfind("# roadprof road", 0), 0u);

  if (std::string(ROADPROF_GNUPLOT).empty()) return;
  const CliResult p =
      RunShell("cd " + ShellQuote(d.path()) + " && sh -c " +
               ShellQuote("ln -s victim.txt p.png.tmp$$.png && exec " + kCli + " psd --in " +
                          ShellQuote(road_) + " --plot p.png >/dev/null"));
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_EQ(Slurp(victim), "VICTIM\n");
  EXPECT_EQ(Slurp(d.File("p.png")).substr(1, 3), "PNG");
}

// Sets a file's (or link's) modification time `age_s` seconds back.
void Age(const std::string& path, double age_s) {
  struct timeval now {};
  ::gettimeofday(&now, nullptr);
  struct timeval times[2] = {now, now};
  times[0].tv_sec -= static_cast<time_t>(age_s);
  times[1].tv_sec -= static_cast<time_t>(age_s);
  ASSERT_EQ(::lutimes(path.c_str(), times), 0) << path;
}

// A temporary left by a killed run (SIGKILL) is removed by the next write
// into its folder once it is old; a fresh one (a run in progress), a link,
// and files of any other naming stay.
TEST_F(OutputsCliTest, OrphanedTemporariesAreCleanedOnTheNextWrite) {
  TempDir d;
  const std::string old_tmp = d.Write(".roadprof-tmp-abcdefghijkl-x.csv", "old");
  const std::string fresh_tmp = d.Write(".roadprof-tmp-abcdefghijkm-x.csv", "fresh");
  const std::string other = d.Write(".roadprof-tmp-short-x.csv", "not ours");
  const std::string mine = d.Write("x.csv.tmp.123", "a user's");
  const std::string link = d.File(".roadprof-tmp-abcdefghijkn-x.csv");
  std::filesystem::create_symlink(mine, link);
  for (const std::string& p : {old_tmp, other, mine, link}) Age(p, 2 * 3600);
  ASSERT_EQ(RunCli({"road", "--class", "C", "--length", "50", "--out", d.File("r.csv")}).exit_code,
            0);
  EXPECT_FALSE(testing::Exists(old_tmp));
  EXPECT_TRUE(testing::Exists(fresh_tmp));
  EXPECT_TRUE(testing::Exists(other));
  EXPECT_TRUE(testing::Exists(mine));
  EXPECT_TRUE(std::filesystem::is_symlink(link));
}

// Empty values are refused, naming the option, not read as "not given".
TEST_F(OutputsCliTest, EmptyValuesAreRefused) {
  TempDir d;
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {Estimate(d.File("e.csv"), ""), "--iri-out"},
      {{"reproduce", "--only", "", "--out", d.File("res")}, "--only"},
      {{"vehicle", "--payload", ""}, "--payload"},
      {{"road", "--class", "C", "--out", ""}, "--out"},
      {{"psd", "--in", road_, "--plot", ""}, "--plot"},
      {{"psd", "--in", road_, "--title", ""}, "--title"},
  };
  for (const auto& [args, option] : cases) {
    const CliResult r = RunCli(args);
    EXPECT_EQ(r.exit_code, 2) << option << "\n" << r.err;
    EXPECT_NE(r.err.find(option), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("empty"), std::string::npos) << r.err;
  }
  EXPECT_TRUE(d.List().empty());
}

// A line break in a path written into a file (the plan's shell commands, a
// CSV's comment lines) would forge a line: refused, nothing written.
TEST_F(OutputsCliTest, ControlCharactersInPathsAreRefused) {
  TempDir d;
  const CliResult r = RunCli({"reproduce", "--quick", "--plan", "--out", d.File("a\nb")});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("control character"), std::string::npos) << r.err;
  const std::string in = d.Write("road\x1b[2J.csv", Slurp(road_));
  const CliResult p = RunCli({"psd", "--in", in, "--out", d.File("p.csv")});
  EXPECT_EQ(p.exit_code, 2) << p.err;
  EXPECT_NE(p.err.find("--in"), std::string::npos) << p.err;
  EXPECT_EQ(d.List().size(), 1u);
}

// With the data on stdout, the summary lines go to stderr: the JSON parses.
TEST_F(OutputsCliTest, SummariesGoToStderrWhenStdoutCarriesData) {
  const CliResult v = RunCli({"vehicle", "--json", "-"});
  ASSERT_EQ(v.exit_code, 0) << v.err;
  EXPECT_EQ(nlohmann::json::parse(v.out).at("format"), "roadprof.vehicle");
  EXPECT_NE(v.err.find("vehicle:"), std::string::npos) << v.err;

  const CliResult t =
      RunCli({"train", "--data", run_, "--hidden", "4", "--epochs", "5", "--quiet", "--out", "-"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_TRUE(nlohmann::json::parse(t.out).contains("format")) << t.out.substr(0, 200);
  EXPECT_NE(t.err.find("wrote -"), std::string::npos) << t.err;
}

}  // namespace
}  // namespace roadprof::cli
