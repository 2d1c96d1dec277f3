// Outputs that never lose or clobber data (docs/reliability.md): regular files replaced atomically, symlinks
// followed (the link stays), devices and FIFOs written in place and never replaced, and every write error (disk
// full, permission, read-only file system, a reader that went away) one line naming the file and the OS error,
// exit code 3.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>

#include "herd/core/error.h"
#include "herd/mission/io.h"
#include "tests/reliability/support.h"

namespace herd::reliability_test {
namespace {

using herd::mission::write_atomic;
using nlohmann::json;

bool is_char_device(const std::string& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}
bool is_fifo(const std::string& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
}
std::vector<std::string> names_in(const std::string& dir) {
  std::vector<std::string> n;
  for (const auto& e : fs::directory_iterator(dir)) n.push_back(e.path().filename().string());
  std::sort(n.begin(), n.end());
  return n;
}

// The environment error write_atomic throws, or "" when it threw nothing.
std::string environment_error(const std::string& path, const std::string& content) {
  try {
    write_atomic(path, content);
  } catch (const herd::Error& e) {
    EXPECT_EQ(e.kind(), herd::Error::Kind::kEnvironment) << e.what();
    EXPECT_EQ(e.file(), path) << e.what();
    return e.what();
  }
  return "";
}

TEST(Output, RegularFileIsReplacedAtomicallyKeepingItsPermissions) {
  TempDir dir("regular");
  const std::string out = dir.file("r.json");
  write_file(out, "old");
  ASSERT_EQ(::chmod(out.c_str(), 0640), 0);
  struct stat before {};
  ASSERT_EQ(::stat(out.c_str(), &before), 0);
  write_atomic(out, "new content\n");
  EXPECT_EQ(read_file(out), "new content\n");
  struct stat after {};
  ASSERT_EQ(::stat(out.c_str(), &after), 0);
  EXPECT_NE(after.st_ino, before.st_ino) << "replaced by a rename, not rewritten in place";
  EXPECT_EQ(after.st_mode & 07777, 0640u);
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"r.json"}) << "no temporary file left";
  write_atomic(dir.file("new.json"), "x");  // a new file
  EXPECT_EQ(read_file(dir.file("new.json")), "x");
}

TEST(Output, SymlinkStaysALinkAndItsTargetIsReplaced) {
  TempDir dir("symlink");
  fs::create_directories(dir.file("sub"));
  write_file(dir.file("sub/target.json"), "old");
  fs::create_symlink("sub/target.json", dir.file("link.json"));  // relative
  fs::create_symlink(dir.file("link.json"), dir.file("link2.json"));  // a chain, absolute
  write_atomic(dir.file("link2.json"), "through two links");
  EXPECT_TRUE(fs::is_symlink(dir.file("link.json")));
  EXPECT_TRUE(fs::is_symlink(dir.file("link2.json")));
  EXPECT_EQ(fs::read_symlink(dir.file("link.json")), fs::path("sub/target.json"));
  EXPECT_EQ(read_file(dir.file("sub/target.json")), "through two links");
  EXPECT_EQ(names_in(dir.file("sub")), std::vector<std::string>{"target.json"});
  // A dangling link: its target is created, the link kept.
  fs::create_symlink("sub/later.json", dir.file("dangling.json"));
  write_atomic(dir.file("dangling.json"), "created");
  EXPECT_TRUE(fs::is_symlink(dir.file("dangling.json")));
  EXPECT_EQ(read_file(dir.file("sub/later.json")), "created");
  // A loop is an environment error, not a hang.
  fs::create_symlink("loop_b", dir.file("loop_a"));
  fs::create_symlink("loop_a", dir.file("loop_b"));
  EXPECT_NE(environment_error(dir.file("loop_a"), "x").find("symbolic links"), std::string::npos);
}

TEST(Output, FifoIsWrittenInPlaceForItsReader) {
  TempDir dir("fifo");
  const std::string p = dir.file("pipe");
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  const std::string content(200000, 'x');  // several pipe buffers
  FifoReader reader(p);
  write_atomic(p, content);
  EXPECT_EQ(reader.finish(), content);
  EXPECT_TRUE(is_fifo(p)) << "the FIFO must not be replaced by a regular file";
}

TEST(Output, AReaderThatGoesAwayIsAnErrorNotADeathBySigpipe) {
  TempDir dir("epipe");
  const std::string p = dir.file("pipe");
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  FifoReader reader(p, 1);  // reads a little, then closes
  const std::string err = environment_error(p, std::string(4 << 20, 'y'));
  reader.finish();
  EXPECT_NE(err.find(std::strerror(EPIPE)), std::string::npos) << err;
  EXPECT_TRUE(is_fifo(p));
}

TEST(Output, DevFullReportsNoSpaceAndStaysADevice) {
  if (!is_char_device("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  struct stat before {};
  ASSERT_EQ(::stat("/dev/full", &before), 0);
  const std::string err = environment_error("/dev/full", "{}\n");
  EXPECT_NE(err.find("/dev/full"), std::string::npos) << err;
  EXPECT_NE(err.find(std::strerror(ENOSPC)), std::string::npos) << err;
  struct stat after {};
  ASSERT_EQ(::stat("/dev/full", &after), 0);
  EXPECT_TRUE(S_ISCHR(after.st_mode));
  EXPECT_EQ(after.st_rdev, before.st_rdev);
  EXPECT_EQ(after.st_ino, before.st_ino);
  write_atomic("/dev/null", "discarded");  // a device that accepts
  EXPECT_TRUE(is_char_device("/dev/null"));
}

TEST(Output, ADirectoryOrAMissingFolderIsAUsageError) {
  TempDir dir("usage");
  for (const std::string& p : {dir.path(), dir.file("missing/r.json")}) {
    try {
      write_atomic(p, "x");
      ADD_FAILURE() << p << ": no error";
    } catch (const herd::Error& e) {
      EXPECT_EQ(e.kind(), herd::Error::Kind::kInput) << e.what();
    }
  }
}

// In a child without the power to ignore permissions: an unwritable folder is EACCES, and the old file stays.
TEST(Output, UnwritableFolderIsAPermissionErrorAndKeepsTheOldFile) {
  TempDir dir("eacces");
  const std::string sub = dir.file("ro");
  fs::create_directories(sub);
  write_file(sub + "/r.json", "old");
  ASSERT_EQ(::chmod(sub.c_str(), 0555), 0);
  ASSERT_EQ(::chmod(dir.path().c_str(), 0755), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(77);
    try {
      write_atomic(sub + "/r.json", "new");
    } catch (const herd::Error& e) {
      const bool ok = e.kind() == herd::Error::Kind::kEnvironment && e.file() == sub + "/r.json" &&
                      std::string(e.what()).find(std::strerror(EACCES)) != std::string::npos;
      ::_exit(ok ? 0 : 2);
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 77) GTEST_SKIP() << "cannot drop root here";
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: no error, 2: wrong error, 3: not a herd::Error";
  EXPECT_EQ(read_file(sub + "/r.json"), "old");
  EXPECT_EQ(names_in(sub), std::vector<std::string>{"r.json"});
}

// ---- the same through the command line: exit codes and the one line on stderr ----

std::string scenario_file(const TempDir& dir) {
  const std::string sc = dir.file("s.json");
  write_file(sc, small_scenario(20.0));
  return sc;
}

TEST(OutputCli, DevFullExitsThreeWithOneLineAndTheDeviceStays) {
  if (!is_char_device("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  TempDir dir("cli_full");
  const auto r = run_herd("simulate " + q(scenario_file(dir)) + " -o /dev/full", dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("/dev/full"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(std::strerror(ENOSPC)), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal"), std::string::npos) << r.err;
  EXPECT_TRUE(is_char_device("/dev/full"));
  // A batch needs a file it can append to and resume from: a device is a usage error, and stays a device.
  const auto b = run_herd("batch " + q(scenario_file(dir)) + " --trials 2 -q -o /dev/full", dir, "batch");
  EXPECT_EQ(b.code, 2) << b.err;
  EXPECT_NE(b.err.find("regular file"), std::string::npos) << b.err;
  EXPECT_TRUE(is_char_device("/dev/full"));
}

TEST(OutputCli, FifoReaderGetsTheWholeResult) {
  TempDir dir("cli_fifo");
  const std::string p = dir.file("result.pipe");
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  FifoReader reader(p);
  const auto r = run_herd("simulate " + q(scenario_file(dir)) + " -o " + q(p), dir);
  const std::string got = reader.finish();
  EXPECT_TRUE(r.code == 0 || r.code == 1) << r.err;
  const json j = json::parse(got, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << got.substr(0, 200);
  EXPECT_EQ(j.value("schema", ""), "herd.result/1");
  EXPECT_TRUE(is_fifo(p));
}

TEST(OutputCli, SymlinkOutputReplacesTheTargetAndKeepsTheLink) {
  TempDir dir("cli_link");
  fs::create_directories(dir.file("store"));
  write_file(dir.file("store/r.json"), "old");
  fs::create_symlink("store/r.json", dir.file("latest.json"));
  const auto r = run_herd("simulate " + q(scenario_file(dir)) + " -o " + q(dir.file("latest.json")), dir);
  EXPECT_TRUE(r.code == 0 || r.code == 1) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir.file("latest.json")));
  EXPECT_EQ(json::parse(read_file(dir.file("store/r.json"))).value("schema", ""), "herd.result/1");
  EXPECT_EQ(names_in(dir.file("store")), std::vector<std::string>{"r.json"});
}

TEST(OutputCli, StdoutAndDevStdoutAreWrittenInPlace) {
  TempDir dir("cli_stdout");
  for (const std::string o : {"-", "/dev/stdout"}) {
    const auto r = run_herd("simulate " + q(scenario_file(dir)) + " -o " + o, dir);
    EXPECT_TRUE(r.code == 0 || r.code == 1) << r.err;
    EXPECT_EQ(json::parse(r.out).value("schema", ""), "herd.result/1") << o;
  }
  // stdout redirected into a full device: the same exit 3 and one line.
  if (!is_char_device("/dev/full")) return;
  const auto r = run_shell(q(HERD_BIN) + " simulate " + q(scenario_file(dir)) + " -o - >/dev/full", dir, "full");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(std::strerror(ENOSPC)), std::string::npos) << r.err;
}

TEST(OutputCli, UnwritableFolderExitsThreeWithThePermissionError) {
  bool ok = false;
  const std::string prefix = unprivileged_prefix(&ok);
  if (!ok) GTEST_SKIP() << "cannot run herd without root's rights here";
  TempDir dir("cli_eacces");
  ASSERT_EQ(::chmod(dir.path().c_str(), 0755), 0);
  const std::string sc = scenario_file(dir);
  ASSERT_EQ(::chmod(sc.c_str(), 0644), 0);
  fs::create_directories(dir.file("ro"));
  ASSERT_EQ(::chmod(dir.file("ro").c_str(), 0555), 0);
  const auto r = run_shell(prefix + q(HERD_BIN) + " simulate " + q(sc) + " -o " + q(dir.file("ro/r.json")), dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(dir.file("ro/r.json")), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(std::strerror(EACCES)), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(dir.file("ro")));
}

TEST(OutputCli, ReadOnlyFileSystemExitsThree) {
  if (!can_mount_tmpfs()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root and a private mount namespace)";
  TempDir dir("cli_erofs");
  fs::create_directories(dir.file("mnt"));
  const auto r = run_shell("unshare --mount --propagation private sh -c 'mount -t tmpfs -o ro,size=64k tmpfs \"$1\" && "
                           "exec \"$2\" simulate \"$3\" -o \"$1/r.json\"' sh " +
                               q(dir.file("mnt")) + " " + q(HERD_BIN) + " " + q(scenario_file(dir)),
                           dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(std::strerror(EROFS)), std::string::npos) << r.err;
}

}  // namespace
}  // namespace herd::reliability_test
