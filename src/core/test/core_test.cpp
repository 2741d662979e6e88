#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "core/file.hpp"
#include "core/hash.hpp"
#include "core/stopwatch.hpp"

namespace baustelle {
namespace {

namespace fs = std::filesystem;

/// A fresh empty folder for one test, removed after it.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("baustelle-core-test-" + std::to_string(::getpid()) + "-" + std::to_string(next_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  int entries() const {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(path_)) ++n;
    return n;
  }

 private:
  static inline int next_ = 0;
  fs::path path_;
};

TEST(Fnv1a, KnownVectors) {
  // Published FNV-1a 64 test vectors.
  EXPECT_EQ(fnv1a64(""), "fnv1a64:cbf29ce484222325");
  EXPECT_EQ(fnv1a64("a"), "fnv1a64:af63dc4c8601ec8c");
  EXPECT_EQ(fnv1a64("foobar"), "fnv1a64:85944171f73967e8");
}

TEST(InputError, NamesFilePlaceAndProblem) {
  const InputError e("d.json", "/parts/3", "no pose");
  EXPECT_STREQ(e.what(), "d.json: /parts/3: no pose");
  EXPECT_EQ(e.file(), "d.json");
  EXPECT_EQ(e.where(), "/parts/3");
  EXPECT_STREQ(InputError("d.json", "", "empty").what(), "d.json: empty");
}

TEST(AtomicWrite, WritesTheBytesAndLeavesNoTemporaryFile) {
  const TempDir dir;
  const std::string path = dir.file("out.json");
  writeFileAtomically(path, std::string("first"));
  writeFileAtomically(path, std::string("second\n"));
  EXPECT_EQ(readTextFile(path), "second\n");
  EXPECT_EQ(dir.entries(), 1);
  // Larger than the write buffer, streamed.
  writeFileAtomically(path, [](std::ostream& out) {
    for (int i = 0; i < 100000; ++i) out << i << ',';
  });
  const std::string text = readTextFile(path);
  EXPECT_EQ(text.substr(0, 6), "0,1,2,");
  EXPECT_EQ(text.substr(text.size() - 6), "99999,");
  EXPECT_EQ(dir.entries(), 1);
}

TEST(AtomicWrite, AFailingWriterKeepsTheOldFileAndRemovesItsTemporary) {
  const TempDir dir;
  const std::string path = dir.file("plan.json");
  writeFileAtomically(path, std::string("old"));
  EXPECT_THROW(writeFileAtomically(path,
                                   [](std::ostream& out) {
                                     out << "half";
                                     throw std::runtime_error("writer failed");
                                   }),
               std::runtime_error);
  EXPECT_EQ(readTextFile(path), "old");
  EXPECT_EQ(dir.entries(), 1);
}

TEST(AtomicWrite, RefusesADirectoryAndAMissingFolderWithInputError) {
  const TempDir dir;
  try {
    writeFileAtomically(dir.file(""), std::string("x"));
    FAIL() << "a directory was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos) << e.what();
  }
  EXPECT_THROW(writeFileAtomically(dir.file("no/such/folder/f.json"), std::string("x")),
               InputError);
  EXPECT_EQ(dir.entries(), 0);
}

TEST(AtomicWrite, RemovesTheTemporaryFileOfAKilledWriter) {
  const TempDir dir;
  const std::string path = dir.file("plan.json");
  // What a writer killed between write and rename leaves: its pid no longer runs (pid_max is at
  // most 2^22 on Linux, so this one never does). A live process's temporary file is kept.
  std::ofstream(dir.file(".plan.json.tmp99999999")) << "stale";
  const std::string live = dir.file(".plan.json.tmp1");
  std::ofstream(live) << "in progress";
  writeFileAtomically(path, std::string("new"));
  EXPECT_FALSE(fs::exists(dir.file(".plan.json.tmp99999999")));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_EQ(readTextFile(path), "new");
}

TEST(ReadTextFile, MissingFileIsAnInputErrorNamingIt) {
  try {
    readTextFile("/no/such/file.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/no/such/file.json");
    EXPECT_NE(std::string(e.what()).find("cannot read"), std::string::npos);
  }
}

TEST(Stopwatch, IsMonotonicAndRestarts) {
  Stopwatch w;
  const double a = w.seconds();
  const double b = w.seconds();
  EXPECT_GE(a, 0);
  EXPECT_GE(b, a);
  w.restart();
  EXPECT_GE(w.seconds(), 0);
}

}  // namespace
}  // namespace baustelle
