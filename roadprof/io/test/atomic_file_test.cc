#include "roadprof/io/atomic_file.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "roadprof/common/error.h"
#include "roadprof/testing/cli.h"

namespace roadprof::io {
namespace {

TEST(AtomicFileTest, CommitWritesUncommittedLeavesNothing) {
  roadprof::testing::TempDir dir;
  const std::string path = dir.File("out.csv");
  {
    AtomicFile f(path);
    f.stream() << "partial";
    // destroyed without Commit(): as if an exception had been thrown
  }
  EXPECT_TRUE(dir.List().empty());
  WriteFileAtomic(path, "whole\n");
  EXPECT_EQ(ReadFile(path), "whole\n");
  {
    AtomicFile f(path);
    f.stream() << "replacement";
  }
  EXPECT_EQ(ReadFile(path), "whole\n") << "a failed write must not touch the old file";
  EXPECT_EQ(dir.List().size(), 1u);
}

TEST(AtomicFileTest, UnwritablePathIsAnInputError) {
  EXPECT_THROW(WriteFileAtomic("/nonexistent-dir/x.csv", "x"), InputError);
  EXPECT_THROW(ReadFile("/nonexistent-dir/x.csv"), InputError);
}

TEST(AtomicFileTest, SignalRemovesTheTemporaryFile) {
  roadprof::testing::TempDir dir;
  const std::string path = dir.File("out.csv");
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      AtomicFile f(path);
      f.stream() << "partial" << std::flush;
      ::raise(sig);
      ::_exit(0);  // not reached: the handler re-raises with the default action
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << sig;
    EXPECT_TRUE(dir.List().empty()) << sig << ": " << dir.List().front();
  }
}

TEST(AtomicFileTest, ResolvesLinksAndRefusesNonRegularTargets) {
  roadprof::testing::TempDir dir;
  std::filesystem::create_directory(dir.File("sub"));
  std::filesystem::create_symlink("sub/target.csv", dir.File("a"));
  std::filesystem::create_symlink("a", dir.File("b"));  // a chain of links
  EXPECT_EQ(ResolveOutput(dir.File("b")).path, dir.path() + "/sub/target.csv");
  EXPECT_TRUE(ResolveOutput("-").to_stdout);
  EXPECT_TRUE(ResolveOutput("/dev/stdout").to_stdout);
  EXPECT_THROW(ResolveOutput(""), InputError);
  EXPECT_THROW(ResolveOutput("/dev/null"), InputError);
  EXPECT_THROW(ResolveOutput(dir.path()), InputError);
  std::filesystem::create_symlink("loop", dir.File("loop"));
  EXPECT_THROW(ResolveOutput(dir.File("loop")), InputError);
  WriteFileAtomic(dir.File("b"), "x");
  EXPECT_TRUE(std::filesystem::is_symlink(dir.File("b")));
  EXPECT_EQ(ReadFile(dir.File("sub/target.csv")), "x");
}

// Temporaries: hidden, of roadprof's naming, with a random part no one can
// guess (two writers of one target never share one), made with O_EXCL.
TEST(AtomicFileTest, TemporaryNamesAreUnpredictable) {
  roadprof::testing::TempDir dir;
  const std::string path = dir.File("out.csv");
  AtomicFile a(path), b(path);
  std::vector<std::string> names = dir.List();
  ASSERT_EQ(names.size(), 2u);
  for (const std::string& n : names) {
    EXPECT_EQ(n.rfind(".roadprof-tmp-", 0), 0u) << n;
    EXPECT_EQ(n.substr(n.size() - 8), "-out.csv") << n;
    EXPECT_EQ(n.find(std::to_string(::getpid())), std::string::npos) << n;
  }
  EXPECT_NE(names[0], names[1]);
  const std::string made = MakeTempFileBeside(path, path);
  EXPECT_EQ(std::filesystem::path(made).filename().string().rfind(".roadprof-tmp-", 0), 0u);
  EXPECT_TRUE(std::filesystem::is_regular_file(made));
}

// Outputs of a set appear only on Commit(), all together; destroyed without
// it, the set leaves every target as it was and no temporary behind. A path
// the set does not declare (a work file) is written at once.
TEST(AtomicFileTest, OutputSetCommitsAllOrNothing) {
  roadprof::testing::TempDir dir;
  const std::string a = dir.File("a.csv"), b = dir.File("b.csv"), work = dir.File("work.txt");
  WriteFileAtomic(a, "old a\n");
  {
    OutputSet set({{"--a", a}, {"--b", b}, {"--c", ""}});
    WriteFileAtomic(a, "new a\n");
    WriteFileAtomic(work, "work\n");
    EXPECT_EQ(ReadFile(a), "old a\n");
    EXPECT_EQ(ReadFile(work), "work\n");
    EXPECT_FALSE(std::filesystem::exists(b));
    // b is never written: an exception on the way
  }
  EXPECT_EQ(ReadFile(a), "old a\n");
  EXPECT_EQ(dir.List().size(), 2u) << "a.csv and work.txt only";
  {
    OutputSet set({{"--a", a}, {"--b", b}});
    WriteFileAtomic(a, "new a\n");
    WriteFileAtomic(b, "new b\n");
    set.Commit();
  }
  EXPECT_EQ(ReadFile(a), "new a\n");
  EXPECT_EQ(ReadFile(b), "new b\n");
  EXPECT_EQ(dir.List().size(), 3u);
}

TEST(AtomicFileTest, OutputSetRefusesBadAndSharedPathsNamingTheOptions) {
  roadprof::testing::TempDir dir;
  auto message = [](std::vector<OutputSet::Output> outputs) {
    try {
      OutputSet set(std::move(outputs));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string a = dir.File("a.csv");
  EXPECT_NE(message({{"--out", a}, {"--plot", dir.File("./a.csv")}})
                .find("--out and --plot name the same file"),
            std::string::npos);
  EXPECT_NE(message({{"--out", "-"}, {"--json", "/dev/stdout"}})
                .find("--out and --json both name standard output"),
            std::string::npos);
  EXPECT_NE(message({{"--out", dir.File("no/a.csv")}}).find("does not exist"), std::string::npos);
  EXPECT_NE(message({{"--out", dir.path()}}).find("field '--out': is a directory"),
            std::string::npos);
  EXPECT_NE(message({{"--out", "/dev/full"}}).find("not a regular file"), std::string::npos);
  EXPECT_NE(message({{"--out", dir.File("a\nb")}}).find("control character"), std::string::npos);
  EXPECT_EQ(message({{"--out", a}, {"--json", "-"}, {"--plot", ""}}), "");
  EXPECT_TRUE(dir.List().empty());
}

TEST(AtomicFileTest, TextChecks) {
  auto message = [](const std::string& text) {
    try {
      RequireUtf8Text(text, "t.csv");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("ok");
  };
  EXPECT_EQ(message("x,y\n1,2\n"), "ok");
  EXPECT_EQ(message("caf\xC3\xA9 \xE2\x80\x93 \xF0\x9F\x9A\x97\n"), "ok");
  EXPECT_EQ(message("\xFF\xFEx\0"), "t.csv:1: UTF-16 text: save the file as UTF-8");
  EXPECT_EQ(message(std::string("x\0y\0", 4)),
            "t.csv:1: UTF-16 text (NUL bytes between the characters): save the file as UTF-8");
  EXPECT_EQ(message("a\nb\n\x89PNG"),
            "t.csv:3: not UTF-8 text (invalid byte 0x89): save the "
            "file as UTF-8 text");
  EXPECT_EQ(message("a\n\x07"), "t.csv:2: not UTF-8 text (control byte 0x07: a binary file?)");
  EXPECT_EQ(message("\xC0\xAF"),
            "t.csv:1: not UTF-8 text (invalid byte 0xC0): save the file as "
            "UTF-8 text");  // overlong '/'
  EXPECT_EQ(message("\xED\xA0\x80"),
            "t.csv:1: not UTF-8 text (invalid byte 0xED): save the file "
            "as UTF-8 text");  // a surrogate
  EXPECT_EQ(message("\xE2\x80"),
            "t.csv:1: not UTF-8 text (invalid byte 0xE2): save the file as "
            "UTF-8 text");  // cut short
}

TEST(AtomicFileTest, SafeNames) {
  for (const std::string& ok :
       {std::string("road1"), std::string("Road_2.E"), std::string("a-b"), std::string(64, 'x')})
    EXPECT_TRUE(IsSafeName(ok)) << ok;
  for (const std::string& bad :
       {std::string(""), std::string(".hidden"), std::string("a/b"), std::string("../x"),
        std::string("a b"), std::string("a\nb"), std::string(65, 'x'), std::string("caf\xC3\xA9")})
    EXPECT_FALSE(IsSafeName(bad)) << bad;
}

}  // namespace
}  // namespace roadprof::io
