// SPDX-License-Identifier: BSD-3-Clause
#include "src/core/atomic_file.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace lrp {
namespace {

namespace fs = std::filesystem;

struct TempDir {
    fs::path path;
    TempDir() {
        char tmpl[] = "/tmp/lrp_atomic_XXXXXX";
        path = mkdtemp(tmpl);
    }
    ~TempDir() { fs::remove_all(path); }
    std::string operator/(const std::string& name) const { return (path / name).string(); }
};

std::string read_all(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(AtomicFile, OutputsThatAreNotRegularFilesAreRefused) {
    TempDir d;
    std::string err;
    EXPECT_TRUE(check_output_path(d / "new.lrp", {}, err)) << err;
    EXPECT_FALSE(check_output_path(d.path.string() + "/", {}, err));
    EXPECT_NE(err.find("names a folder"), std::string::npos) << err;
    EXPECT_FALSE(check_output_path(d.path.string(), {}, err));
    EXPECT_NE(err.find("is a folder"), std::string::npos) << err;
    EXPECT_FALSE(check_output_path(d / "missing/x.lrp", {}, err));
    EXPECT_EQ(err, d / "missing/x.lrp" + ": folder " + d / "missing" + " does not exist");
    ASSERT_EQ(mkfifo((d / "fifo").c_str(), 0600), 0);
    EXPECT_FALSE(check_output_path(d / "fifo", {}, err));
    EXPECT_NE(err.find("not a regular file"), std::string::npos) << err;
    // And a write through the library refuses it at commit too, leaving the FIFO as it was.
    EXPECT_FALSE(write_file_atomic(d / "fifo", "data", err));
    struct stat st;
    ASSERT_EQ(lstat((d / "fifo").c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode));
    EXPECT_EQ(std::distance(fs::directory_iterator(d.path), fs::directory_iterator()), 1);  // no temp left
}

TEST(AtomicFile, ReadOnlyFilesAreKeptAndModesCarriedOver) {
    // Replacing a 0444 file used to leave a 0644 one in its place: now it is refused, for root
    // too (by its mode bits), and the file is as it was.
    TempDir d;
    std::string err;
    ASSERT_TRUE(write_file_atomic(d / "locked.osl", "kept", err)) << err;
    ASSERT_EQ(chmod((d / "locked.osl").c_str(), 0444), 0);
    EXPECT_FALSE(check_output_path(d / "locked.osl", {}, err));
    EXPECT_EQ(err, d / "locked.osl" + ": exists and is read-only (mode 0444); lrpnoise does not replace it");
    EXPECT_FALSE(write_file_atomic(d / "locked.osl", "new", err));
    EXPECT_EQ(read_all(d / "locked.osl"), "kept");
    struct stat st;
    ASSERT_EQ(stat((d / "locked.osl").c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0444u);
    // A writable file replaced keeps its mode (0664 here, not the umask's).
    ASSERT_TRUE(write_file_atomic(d / "shared.osl", "old", err)) << err;
    ASSERT_EQ(chmod((d / "shared.osl").c_str(), 0664), 0);
    ASSERT_TRUE(write_file_atomic(d / "shared.osl", "new", err)) << err;
    ASSERT_EQ(stat((d / "shared.osl").c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0664u);
    EXPECT_EQ(read_all(d / "shared.osl"), "new");
    EXPECT_EQ(std::distance(fs::directory_iterator(d.path), fs::directory_iterator()), 2);  // no temp left
}

TEST(AtomicFile, AnInputIsNeverTheOutputThroughLinksEither) {
    TempDir d;
    std::string err;
    ASSERT_TRUE(write_file_atomic(d / "in.png", "example", err)) << err;
    ASSERT_EQ(link((d / "in.png").c_str(), (d / "hard.png").c_str()), 0);
    ASSERT_EQ(symlink("in.png", (d / "soft.png").c_str()), 0);
    for (const char* out : {"in.png", "hard.png", "soft.png"}) {
        EXPECT_FALSE(check_output_path(d / out, {d / "in.png"}, err)) << out;
        EXPECT_NE(err.find("is the input"), std::string::npos) << err;
    }
    EXPECT_FALSE(check_output_path(d / "in.png", {d / "soft.png"}, err));
    EXPECT_TRUE(check_output_path(d / "other.png", {d / "in.png"}, err)) << err;
}

TEST(AtomicFile, SymlinksAreWrittenThrough) {
    TempDir d;
    std::string err;
    ASSERT_TRUE(fs::create_directory(d.path / "real"));
    ASSERT_EQ(symlink("real/target.lrp", (d / "link.lrp").c_str()), 0);  // dangling for now
    EXPECT_EQ(resolve_output_path(d / "link.lrp"), d / "real/target.lrp");
    ASSERT_TRUE(write_file_atomic(d / "link.lrp", "one", err)) << err;
    EXPECT_TRUE(fs::is_symlink(d / "link.lrp"));
    EXPECT_EQ(read_all(d / "real/target.lrp"), "one");
    ASSERT_TRUE(write_file_atomic(d / "link.lrp", "two", err)) << err;
    EXPECT_TRUE(fs::is_symlink(d / "link.lrp"));
    EXPECT_EQ(read_all(d / "real/target.lrp"), "two");
    EXPECT_TRUE(same_target(d / "link.lrp", d / "real/../real/target.lrp"));
    EXPECT_FALSE(same_target(d / "link.lrp", d / "other.lrp"));
}

TEST(AtomicFile, StaleTemporariesOfDeadProcessesAreRemoved) {
    TempDir d;
    std::string temp;
    // A child makes a pending file and is killed before it can commit or discard it.
    const pid_t child = fork();
    if (child == 0) {
        PendingFile pending(d / "out.exr");
        std::ofstream(pending.temp_path()) << "partial";
        std::ofstream(d / "name.txt") << pending.temp_path();
        raise(SIGKILL);
    }
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status));
    temp = read_all(d / "name.txt");
    ASSERT_TRUE(fs::exists(temp));
    EXPECT_TRUE(is_pending_name(fs::path(temp).filename().string(), "out.exr"));
    EXPECT_FALSE(is_pending_name("out.exr", "out.exr"));
    EXPECT_FALSE(is_pending_name(".out.exr.tmp.x.1.host.exr", "out.exr"));
    // A live process's temporary file (this one's) is kept; the dead one's goes with the next write.
    PendingFile mine(d / "out.exr");
    std::ofstream(mine.temp_path()) << "mine";
    EXPECT_FALSE(fs::exists(temp));
    PendingFile another(d / "out.exr");
    EXPECT_TRUE(fs::exists(mine.temp_path()));
}

TEST(AtomicFile, RemovePendingFilesNowUnlinksLiveTemporaries) {
    TempDir d;
    PendingFile a(d / "a.exr"), b(d / "b.png");
    std::ofstream(a.temp_path()) << "a";
    std::ofstream(b.temp_path()) << "b";
    remove_pending_files_now();
    EXPECT_FALSE(fs::exists(a.temp_path()));
    EXPECT_FALSE(fs::exists(b.temp_path()));
}

}  // namespace
}  // namespace lrp
