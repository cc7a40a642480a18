// Hostile input through the real binary, across commands: each class of bad
// input or hostile environment that once broke a command, now refused
// cleanly (exit 2, a message naming the place, no output) or handled.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "roadprof/io/csv.h"
#include "roadprof/testing/cli.h"
#include "roadprof/testing/data.h"

namespace roadprof::cli {
namespace {

using roadprof::testing::Exists;
using roadprof::testing::RunCli;
using roadprof::testing::ShellQuote;
using roadprof::testing::Slurp;
using roadprof::testing::TempDir;
namespace fs = std::filesystem;

using roadprof::testing::kProfile1;

using roadprof::testing::Has;

bool NoTempFiles(const TempDir& dir) {
  for (const auto& n : dir.List())
    if (Has(n, ".tmp") || Has(n, ".roadprof-tmp-")) return false;
  return true;
}

// A short road for inputs.
std::string SmallRoad(const TempDir& dir, const std::string& name = "r.csv") {
  const std::string path = dir.File(name);
  const auto r = RunCli({"road", "--class", "C", "--length", "200", "--out", path});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return path;
}

// 9.1: outputs write through symlinks, refuse devices and folders, keep the
// mode, stream to stdout for - and /dev/stdout, and refuse an empty path.
TEST(HardeningCliTest, OutputsFollowLinksRefuseDevicesAndKeepTheMode) {
  TempDir dir;
  const std::string real = dir.File("real.csv"), link = dir.File("link.csv");
  fs::create_symlink("real.csv", link);  // dangling: the target is created
  auto r = RunCli({"road", "--class", "C", "--length", "100", "--out", link});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_TRUE(fs::is_regular_file(real));
  const std::string first = Slurp(real);
  // Over an existing mode-600 target reached through the link.
  fs::permissions(real, fs::perms::owner_read | fs::perms::owner_write);
  r = RunCli({"road", "--class", "D", "--length", "100", "--out", link});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_NE(Slurp(real), first);
  EXPECT_EQ(fs::status(real).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_TRUE(NoTempFiles(dir));

  // A device is refused and stays a device.
  r = RunCli({"road", "--class", "C", "--length", "100", "--out", "/dev/full"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "/dev/full: field '--out': is not a regular file")) << r.err;
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  r = RunCli({"iri", "--in", kProfile1, "--out", dir.path()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "is a directory")) << r.err;

  // Standard output: the CSV on stdout, the summary on stderr.
  for (const char* out : {"-", "/dev/stdout"}) {
    r = RunCli({"road", "--class", "C", "--length", "100", "--out", out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const io::CsvTable t = io::ParseCsv(r.out, "stdout");
    EXPECT_EQ(t.rows(), 2001) << out;
    EXPECT_TRUE(Has(r.err, "wrote " + std::string(out))) << r.err;
  }
  r = RunCli({"psd", "--in", kProfile1, "--out", "-"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(io::ParseCsv(r.out, "stdout").names[0], "n_cpm");

  // An empty path names nothing.
  r = RunCli({"iri", "--in", kProfile1, "--out", ""});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "empty")) << r.err;
  r = RunCli({"iri", "--in", "", "--out", dir.File("x.csv")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "empty")) << r.err;
  EXPECT_TRUE(NoTempFiles(dir));
}

// 9.8: a signal while writing leaves no temporary file. SIGXFSZ is made
// deterministic with a file-size limit; SIGTERM is sent while the
// temporary file exists (a 2^21-sample road takes about a second to write).
TEST(HardeningCliTest, SignalsWhileWritingLeaveNoTemporaryFile) {
  TempDir dir;
  const std::string out = dir.File("big.csv");
  const std::string cmd = "ulimit -f 64; exec " + ShellQuote(ROADPROF_CLI) +
                          " road --class C --length 20000 --out " + ShellQuote(out) +
                          " >/dev/null 2>&1";
  const int status = std::system(("sh -c " + ShellQuote(cmd)).c_str());
  // The shell reports the death of its exec'd child as 128 + signal.
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 128 + SIGXFSZ) << status;
  EXPECT_TRUE(dir.List().empty()) << dir.List().size();

  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    ::execl(ROADPROF_CLI, ROADPROF_CLI, "road", "--class", "C", "--length", "104857.6", "--tracks",
            "1", "--out", out.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  bool seen = false;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!seen && std::chrono::steady_clock::now() < until) {
    seen = !NoTempFiles(dir);
    if (!seen) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ASSERT_TRUE(seen) << "the temporary file never appeared";
  ::kill(pid, SIGTERM);
  int st = 0;
  ::waitpid(pid, &st, 0);
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGTERM) << st;
  EXPECT_TRUE(dir.List().empty()) << dir.List().front();
}

// 9.4: a profile far from the origin (chainage 1e7 m and more) ends, and
// gives the IRI of the same profile at 0.
TEST(HardeningCliTest, IriOfAProfileFarFromTheOrigin) {
  TempDir dir;
  const Mat m = io::ReadNumericText(kProfile1, 2);
  const auto base = RunCli({"iri", "--in", kProfile1});
  ASSERT_EQ(base.exit_code, 0) << base.err;
  const io::CsvTable b = io::ParseCsv(base.out, "base");
  for (double x0 : {1e7, 3e9}) {
    std::string text;
    char line[96];
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      std::snprintf(line, sizeof line, "%.17g %.17g\n", x0 + m(i, 0), m(i, 1));
      text += line;
    }
    const auto r = RunCli({"iri", "--in", dir.Write("far.txt", text)});
    ASSERT_EQ(r.exit_code, 0) << x0 << ": " << r.err;
    const io::CsvTable t = io::ParseCsv(r.out, "far");
    ASSERT_EQ(t.rows(), b.rows());
    for (int k = 0; k < t.rows(); ++k) {
      EXPECT_NEAR(t.data(k, 0) - x0, b.data(k, 0), 1e-6 * x0 * 1e-9 + 1e-3);
      EXPECT_NEAR(t.data(k, 2), b.data(k, 2), 1e-6 * b.data(k, 2)) << x0 << " segment " << k;
    }
  }
}

// 9.5: sizes are estimated before any work and refused with exit 2.
TEST(HardeningCliTest, SizesAreRefusedBeforeWork) {
  TempDir dir;
  // A length within the road-length range whose samples exceed the limit,
  // and a length beyond the range.
  auto r = RunCli(
      {"road", "--class", "C", "--length", "1e6", "--spacing", "0.01", "--out", dir.File("o.csv")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "field '--length'") && Has(r.err, "limit")) << r.err;
  r = RunCli({"road", "--class", "C", "--length", "5e7", "--out", dir.File("o.csv")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "field '--length'") && Has(r.err, "must be in (0, 1e+07] m")) << r.err;
  r = RunCli({"iri", "--in", kProfile1, "--segment", "1e-6", "--out", dir.File("o.csv")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "field '--segment'") && Has(r.err, "shorter than the sample spacing"))
      << r.err;
  for (const char* dev : {"/dev/zero", "/dev/urandom"}) {
    r = RunCli({"psd", "--in", dev, "--out", dir.File("o.csv")});
    EXPECT_EQ(r.exit_code, 2) << dev;
    EXPECT_TRUE(Has(r.err, "is not a regular file")) << r.err;
  }
  const std::string fifo = dir.File("fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  r = RunCli({"classify", "--in", fifo});  // must not wait for a writer
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "is not a regular file")) << r.err;
  // A sparse 1 GiB file: refused from its size, without reading it.
  const std::string sparse = dir.File("sparse.csv");
  { std::ofstream(sparse) << "x_m,left_m,right_m\n"; }
  fs::resize_file(sparse, 1ull << 30);
  r = RunCli({"iri", "--in", sparse});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "1024 MiB, above roadprof's input limit of 256 MiB")) << r.err;
  fs::remove(sparse);
  fs::remove(fifo);
  EXPECT_EQ(dir.List().size(), 0u);
  for (const char* cmd : {"road", "psd", "iri", "classify"}) {
    r = RunCli({cmd, "--help"});
    EXPECT_TRUE(Has(r.out, cmd == std::string("road") ? "4e6 samples" : "256 MiB")) << cmd;
  }
}

// 9.6: no command writes inf or NaN; implausible inputs are refused by line.
TEST(HardeningCliTest, NonFiniteResultsAreNeverWritten) {
  TempDir dir;
  auto r = RunCli({"road", "--gd-n0", "1e9", "--out", dir.File("o.csv")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "field '--gd-n0'") && Has(r.err, "plausible range")) << r.err;
  for (const char* big : {"1e300", "1e308", "-2e4"}) {
    std::string text = "x_m,left_m,right_m\n0,0,0\n0.25," + std::string(big) + ",0\n";
    for (int i = 2; i < 64; ++i) text += std::to_string(0.25 * i) + ",0,0\n";
    const std::string in = dir.Write("in.csv", text);
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"psd", "--in", in, "--out", dir.File("o.csv")},
          std::vector<std::string>{"iri", "--in", in, "--segment", "1", "--out", dir.File("o.csv")},
          std::vector<std::string>{"simulate", "--road", in, "--out", dir.File("o.csv")}}) {
      r = RunCli(args);
      EXPECT_EQ(r.exit_code, 2) << args[0] << " " << big << ": " << r.err;
      EXPECT_TRUE(Has(r.err, "in.csv:3: field 'left_m'")) << args[0] << ": " << r.err;
    }
  }
  // A time series: values beyond 1e100 would overflow the PSD.
  const std::string ts = dir.Write(
      "in.csv",
      "t_s,acc\n0,0\n0.01,1e200\n0.02,0\n0.03,0\n0.04,0\n0.05,0\n0.06,0\n0.07,0\n0.08,0\n");
  r = RunCli({"psd", "--in", ts, "--column", "acc", "--out", dir.File("o.csv")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "in.csv:3: field 'acc'")) << r.err;
  EXPECT_FALSE(Exists(dir.File("o.csv")));
}

// 9.7: one strict seed and number parser for every command; TOML integers
// are checked against their target type.
TEST(HardeningCliTest, SeedsAndIntegersAreNeverWrapped) {
  TempDir dir;
  for (const char* bad : {"-1", "18446744073709551616", "99999999999999999999999", "1.5", "0x10"}) {
    const auto r = RunCli(
        {"road", "--class", "C", "--length", "100", "--seed", bad, "--out", dir.File("o.csv")});
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_TRUE(Has(r.err, "--seed")) << bad << ": " << r.err;
  }
  EXPECT_FALSE(Exists(dir.File("o.csv")));
  auto r = RunCli({"road", "--class", "C", "--length", "100", "--seed", "18446744073709551615",
                   "--out", dir.File("o.csv")});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Has(Slurp(dir.File("o.csv")), "seed 18446744073709551615"));
  // Other commands get the same parser.
  r = RunCli({"simulate", "--road", dir.File("o.csv"), "--seed", "-1", "--out", dir.File("s.csv")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "--seed")) << r.err;
  r = RunCli({"road", "--class", "C", "--tracks", "4294967298", "--out", dir.File("t.csv")});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  // A study's integers: out of range for an int, negative seeds.
  std::string text = Slurp(std::string(ROADPROF_DATA_DIR) + "/studies/paper.toml");
  for (const auto& [from, to, key] : {std::tuple<std::string, std::string, std::string>{
                                          "epochs = 1000", "epochs = 4294967297", "network.epochs"},
                                      {"seed = 101", "seed = -1", "roads[0].seed"},
                                      {"noise_seed = 7", "noise_seed = -7", "noise_seed"}}) {
    std::string t = text;
    ASSERT_NE(t.find(from), std::string::npos) << from;
    t.replace(t.find(from), from.size(), to);
    const std::string path = dir.Write("s.toml", t);
    const int line = 1 + static_cast<int>(std::count(t.begin(), t.begin() + t.find(to), '\n'));
    r = RunCli({"reproduce", "--study", path, "--out", dir.File("res")});
    EXPECT_EQ(r.exit_code, 2) << key;
    EXPECT_TRUE(Has(r.err, path + ":" + std::to_string(line) + ": field '" + key + "'")) << r.err;
    EXPECT_FALSE(Exists(dir.File("res")));
  }
}

// 9.9: messages say what is wrong and where, briefly, without raw bytes: a
// 10 MB cell is cut.
TEST(HardeningCliTest, CutsAHugeCellInMessages) {
  TempDir dir;
  const std::string huge(10 << 20, '7');
  auto r = RunCli({"iri", "--in", dir.Write("in.csv", "x_m,left_m\n0,0\n0.25,x" + huge + "\n")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "in.csv:3: field 'left_m': not a number")) << r.err.substr(0, 300);
  EXPECT_LT(r.err.size(), 400u);
}

// 9.9: binary and UTF-16 files are named as such; no raw control byte is echoed.
TEST(HardeningCliTest, NamesBinaryAndUtf16Files) {
  TempDir dir;
  roadprof::testing::CliResult r;
  const std::string bin = "x_m,left_m\n0,0\n0.25,\x1b[31m\x01\x02\n";
  r = RunCli({"psd", "--in", dir.Write("in.csv", bin)});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "in.csv:3: not UTF-8 text")) << r.err;
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos);
  std::string u16 = "\xFF\xFE";
  for (char c : std::string("x z\n0 0\n")) u16 += std::string{c, '\0'};
  r = RunCli({"psd", "--in", dir.Write("in.csv", u16)});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "UTF-16 text: save the file as UTF-8")) << r.err;
  r = RunCli({"psd", "--in", dir.Write("in.csv", u16.substr(2))});  // no BOM
  EXPECT_TRUE(Has(r.err, "UTF-16")) << r.err;
}

// 9.9: JSON with a number too large for a double, and a version too large for an int.
TEST(HardeningCliTest, RefusesJsonNumbersOutOfRange) {
  TempDir dir;
  roadprof::testing::CliResult r;
  const std::string data = dir.Write("run.csv", "t_s\n0\n");
  r = RunCli({"estimate", "--model",
              dir.Write("m.json", "{\n \"format\": \"roadprof-narx\",\n \"x\": 1e999\n}\n"),
              "--data", data, "--out", dir.File("e.csv")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "m.json:3: column 7: invalid JSON: number overflow parsing '1e999'"))
      << r.err;
  r = RunCli(
      {"estimate", "--model",
       dir.Write("m.json", R"({"format": "roadprof-narx", "format_version": 99999999999999})"),
       "--data", data, "--out", dir.File("e.csv")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "version 99999999999999 is not supported")) << r.err;
}

TEST(HardeningCliTest, ReadsAHeaderlessProfileWithAByteOrderMark) {
  TempDir dir;
  roadprof::testing::CliResult r;
  r = RunCli({"iri", "--in", dir.Write("bom.txt", "\xEF\xBB\xBF" + Slurp(kProfile1))});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(io::ParseCsv(r.out, "bom").data,
            io::ParseCsv(RunCli({"iri", "--in", kProfile1}).out, "plain").data);
}

// 9.9: misspelt options get the nearest valid one; options name themselves.
TEST(HardeningCliTest, OptionMessagesNameTheOption) {
  TempDir dir;
  roadprof::testing::CliResult r;
  for (const auto& [args, hint] :
       {std::pair<std::vector<std::string>, std::string>{
            {"road", "--gd_n0", "100", "--out", "x.csv"}, "--gd-n0"},
        {{"road", "--class", "C", "--wavines", "2", "--out", "x.csv"}, "--waviness"},
        {{"psd", "--in", kProfile1, "--segment_length", "64"}, "--segment"},
        {{"psd", "--in", kProfile1, "segment_length=64"}, "--segment"}}) {
    r = RunCli(args);
    EXPECT_EQ(r.exit_code, 2) << args[1];
    EXPECT_TRUE(Has(r.err, "did you mean " + hint + "?")) << r.err;
  }
  // Non-finite numbers in options.
  for (const char* v : {"1e999", "inf", "nan"}) {
    r = RunCli({"road", "--class", "C", "--length", v, "--out", dir.File("o.csv")});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(Has(r.err, "--length") && Has(r.err, "not a finite number")) << r.err;
  }
  // Library field names come out as option names.
  r = RunCli({"road", "--class", "C", "--waviness", "20", "--out", dir.File("o.csv")});
  EXPECT_TRUE(Has(r.err, "field '--waviness'")) << r.err;
  r = RunCli({"psd", "--in", kProfile1, "--segment", "4", "--out", dir.File("o.csv")});
  EXPECT_TRUE(Has(r.err, "field '--segment'")) << r.err;
  EXPECT_FALSE(Exists(dir.File("o.csv")));
}

// 9.9: study values are checked with file, line and key.
TEST(HardeningCliTest, StudyValuesNameFileLineAndKey) {
  TempDir dir;
  const std::string text = Slurp(std::string(ROADPROF_DATA_DIR) + "/studies/paper.toml");
  for (const auto& [from, to, key] :
       {std::tuple<std::string, std::string, std::string>{"class = \"E\"", "gd_n0_m3 = inf",
                                                          "roads[0].gd_n0_m3"},
        {"length_m = 1000", "length_m = 1e300", "roads[0].length_m"},
        {"length_m = 1000", "length_m = 5e6", "roads[0].length_m"},
        {"class = \"E\"", "gd_n0_m3 = 50", "roads[0].gd_n0_m3"},
        {"noise_rms_m_per_s2 = 0", "noise_rms_m_per_s2 = inf", "noise_rms_m_per_s2"},
        {"noise_rms_m_per_s2 = 0", "noise_rms_m_per_s2 = 1e300", "noise_rms_m_per_s2"},
        {"skip_m = 37.7", "skip_m = nan", "skip_m"},
        {"amplitudes = \"fixed\"", "amplitudes = \"rayleigh\"", "roads[0].amplitudes"},
        {"name = \"road1\"", "name = \"../../../escaped_road4\"", "roads[0].name"},
        {"name = \"road1\"", "name = \".hidden\"", "roads[0].name"},
        {"name = \"road1\"", "name = \"a/b\"", "roads[0].name"},
        {"name = \"paper\"", "name = \"two\\nlines\"", "name"}}) {
    std::string t = text;
    ASSERT_NE(t.find(from), std::string::npos) << from;
    t.replace(t.find(from), from.size(), to);
    if (key == "roads[0].name") {
      // Keep the combinations valid: rename the road everywhere.
      const std::string n = to.substr(8, to.size() - 9);
      for (size_t p; (p = t.find("\"road1\"")) != std::string::npos;)
        t.replace(p, 7, "\"" + n + "\"");
    }
    const std::string path = dir.Write("s.toml", t);
    const int line = 1 + static_cast<int>(std::count(t.begin(), t.begin() + t.find(to), '\n'));
    const auto r = RunCli({"reproduce", "--study", path, "--out", dir.File("res")});
    EXPECT_EQ(r.exit_code, 2) << to;
    EXPECT_TRUE(Has(r.err, path + ":" + std::to_string(line) + ": field '" + key + "'"))
        << to << ": " << r.err;
    EXPECT_FALSE(Exists(dir.File("res")));
    EXPECT_FALSE(Exists(dir.path() + "/../../escaped_road4.csv"));
  }
}

// A line break in a vehicle name never reaches a CSV comment: the vehicle
// reader refuses control characters in names (and io's comment writer
// escapes them for any other source: CsvTest.CommentsStayOneLineEach).
TEST(HardeningCliTest, ALineBreakInANameIsRefused) {
  TempDir dir;
  const std::string road = SmallRoad(dir);
  std::string veh = Slurp(std::string(ROADPROF_DATA_DIR) + "/vehicles/jeep.toml");
  const size_t at = veh.find("name = \"");
  ASSERT_NE(at, std::string::npos);
  veh.insert(at + 8, "line one\\nx_m,evil\\n");
  const auto r = RunCli({"simulate", "--road", road, "--vehicle", dir.Write("v.toml", veh), "--out",
                         dir.File("run.csv")});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "name")) << r.err;
  EXPECT_FALSE(Exists(dir.File("run.csv")));
}

// 8.6: random amplitudes by default, fixed on request, said in the file.
TEST(HardeningCliTest, RoadAmplitudesRandomByDefaultAndRecorded) {
  TempDir dir;
  const std::vector<std::string> base = {"road", "--class", "E", "--length", "200", "--seed", "3"};
  auto a = base, f = base, bad = base;
  a.insert(a.end(), {"--out", dir.File("random.csv")});
  f.insert(f.end(), {"--amplitudes", "fixed", "--out", dir.File("fixed.csv")});
  bad.insert(bad.end(), {"--amplitudes", "rayleigh", "--out", dir.File("bad.csv")});
  ASSERT_EQ(RunCli(a).exit_code, 0);
  ASSERT_EQ(RunCli(f).exit_code, 0);
  const auto rb = RunCli(bad);
  EXPECT_EQ(rb.exit_code, 2);
  EXPECT_TRUE(Has(rb.err, "field '--amplitudes'")) << rb.err;
  const io::CsvTable tr = io::ReadCsv(dir.File("random.csv")),
                     tf = io::ReadCsv(dir.File("fixed.csv"));
  ASSERT_EQ(tr.comments.size(), 1u);
  EXPECT_TRUE(Has(tr.comments[0], "random amplitudes")) << tr.comments[0];
  EXPECT_TRUE(Has(tf.comments[0], "fixed amplitudes")) << tf.comments[0];
  EXPECT_NE(tr.Column("left_m"), tf.Column("left_m"));
  const auto h = RunCli({"road", "--help"});
  EXPECT_TRUE(Has(h.out, "--amplitudes TEXT=random")) << h.out;
  // The paper study keeps fixed amplitudes, so that it reproduces.
  const auto p = RunCli({"reproduce", "--print-study"});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const std::string shipped = Slurp(std::string(ROADPROF_DATA_DIR) + "/studies/paper.toml");
  EXPECT_TRUE(Has(p.out, "amplitudes = \"fixed\""));
  EXPECT_TRUE(Has(shipped, "amplitudes = \"fixed\""));
}

// A file cut short inside its last number still parses as numbers: an
// LRFI .crg whose last field "1.000E-03" is cut to "1.000" gave a 1 m
// height, a CSV cut in its last number a wrong sample. Every text reader
// now requires the final line break, says "truncated?", and writes nothing.
TEST(HardeningCliTest, FilesCutInsideTheirLastNumberAreRefusedAsTruncated) {
  TempDir dir;
  std::string crg = Slurp(std::string(ROADPROF_DATA_DIR) + "/roads/handmade_straight.crg");
  ASSERT_EQ(crg.back(), '\n');
  // The last row's last field: 1.000E-03, whole, then cut.
  const size_t last_row = crg.rfind('\n', crg.size() - 2) + 1;
  crg.replace(crg.size() - 11, 10, " 1.000E-03");
  const int lines = static_cast<int>(std::count(crg.begin(), crg.end(), '\n'));
  const std::string out = dir.Write("out.csv", "PRECIOUS");
  auto r = RunCli({"road", "--from", dir.Write("whole.crg", crg), "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  dir.Write("out.csv", "PRECIOUS");
  const std::string cut = crg.substr(0, crg.size() - 5);  // "... 1.000"
  ASSERT_GT(cut.size(), last_row);
  ASSERT_EQ(cut.substr(cut.size() - 6), " 1.000");
  r = RunCli({"road", "--from", dir.Write("cut.crg", cut), "--out", out});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(Has(r.err, "cut.crg:" + std::to_string(lines) + ": ")) << r.err;
  EXPECT_TRUE(Has(r.err, "truncated?")) << r.err;
  EXPECT_EQ(Slurp(out), "PRECIOUS");

  // A road CSV (as roadprof wrote it) cut inside its last number, read by
  // each command that reads one; and a profiler's "x z" text cut so.
  const std::string road = Slurp(SmallRoad(dir));
  ASSERT_EQ(road.back(), '\n');
  const std::string cut_csv = dir.Write("cut.csv", road.substr(0, road.size() - 4));
  const std::string cut_txt = dir.Write("cut.txt", "0 0.001\n0.25 0.002\n0.5 0.00");
  const std::vector<std::vector<std::string>> commands = {
      {"road", "--from", cut_csv, "--out", out},
      {"road", "--from", cut_txt, "--out", out},
      {"psd", "--in", cut_csv, "--out", out},
      {"iri", "--in", cut_txt, "--out", out},
      {"simulate", "--road", cut_csv, "--out", out}};
  for (const auto& args : commands) {
    r = RunCli(args);
    EXPECT_EQ(r.exit_code, 2) << args[0] << " " << args[2] << ": " << r.err;
    EXPECT_TRUE(Has(r.err, args[2] + ":")) << r.err;
    EXPECT_TRUE(Has(r.err, "truncated?")) << r.err;
    EXPECT_EQ(Slurp(out), "PRECIOUS") << args[0];
  }
  EXPECT_TRUE(NoTempFiles(dir));
}

}  // namespace
}  // namespace roadprof::cli
