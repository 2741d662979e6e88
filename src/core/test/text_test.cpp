// Input text checks (core/text.hpp) and the refusals of readTextFile (core/file.hpp).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "core/file.hpp"
#include "core/limits.hpp"
#include "core/text.hpp"

namespace baustelle {
namespace {

namespace fs = std::filesystem;

/// The InputError message of f(), or "" when it throws none.
template <typename F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Utf8, AcceptsWellFormedTextAndFindsTheFirstBadByte) {
  EXPECT_FALSE(firstInvalidUtf8(""));
  EXPECT_FALSE(firstInvalidUtf8("P000 \xc3\xa4 \xe2\x82\xac \xf0\x9f\x98\x80"));
  EXPECT_EQ(firstInvalidUtf8("ab\xff"), 2u);
  EXPECT_EQ(firstInvalidUtf8("a\xc3"), 1u);             // truncated
  EXPECT_EQ(firstInvalidUtf8("\xc0\xaf"), 0u);          // overlong '/'
  EXPECT_EQ(firstInvalidUtf8("x\xed\xa0\x80"), 1u);     // a surrogate
  EXPECT_EQ(firstInvalidUtf8("\xf4\x90\x80\x80"), 0u);  // above U+10FFFF
  EXPECT_EQ(errorOf([] { requireUtf8("ok\nb\xfe", "f.obj"); }),
            "f.obj: line 2, column 2: not UTF-8 text");
}

TEST(Quoted, ShortensLongInputAtACharacterBoundary) {
  EXPECT_EQ(abbreviated("1.5"), "1.5");
  const std::string digits(100000, '9');
  const std::string q = abbreviated(digits);
  EXPECT_LT(q.size(), 80u);
  EXPECT_NE(q.find("(100000 bytes)"), std::string::npos);
  const std::string q2 = abbreviated(std::string(39, 'a') + "\xc3\xa4" + std::string(10, 'b'));
  EXPECT_FALSE(firstInvalidUtf8(q2)) << q2;
}

TEST(Nesting, JsonDepthIsCountedOutsideStrings) {
  EXPECT_EQ(errorOf([] { requireJsonNesting("[[[1]]]", "f", 3); }), "");
  EXPECT_EQ(errorOf([] { requireJsonNesting("[[[[1]]]]", "f", 3); }),
            "f: line 1, column 4: arrays and objects nested deeper than 3 levels");
  EXPECT_EQ(errorOf([] { requireJsonNesting(R"({"a": "[[[[\"[[[["})", "f", 3); }), "");
  // 100000 levels: refused without recursion.
  EXPECT_NE(errorOf([] { requireJsonNesting(std::string(100000, '['), "f", limits::kMaxNesting); }),
            "");
}

TEST(Nesting, XmlDepthSkipsCommentsCdataAndSelfClosingElements) {
  EXPECT_EQ(errorOf([] {
              requireXmlNesting(
                  "<?xml version='1.0'?><!DOCTYPE r [<!ENTITY e 'x'>]><r><!-- <a><a><a> -->"
                  "<a x='>' y=\"<b>\"><b/><b/></a><![CDATA[<c><c><c>]]></r>",
                  "u.urdf", 2);
            }),
            "");
  EXPECT_EQ(errorOf([] { requireXmlNesting("<r>\n <a><b></b></a></r>", "u.urdf", 2); }),
            "u.urdf: line 2, column 5: elements nested deeper than 2 levels");
  std::string deep;
  for (int i = 0; i < 50000; ++i) deep += "<a>";
  EXPECT_NE(errorOf([&] { requireXmlNesting(deep, "u.urdf", limits::kMaxNesting); }), "");
}

class ReadTextFileLimits : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("baustelle-read-test-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(ReadTextFileLimits, RefusesDirectoriesDevicesAndFifosAtOnce) {
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(errorOf([&] { readTextFile(dir_.string()); }),
            dir_.string() + ": cannot read: it is a directory");
  EXPECT_EQ(errorOf([] { readTextFile("/dev/zero"); }),
            "/dev/zero: cannot read: not a regular file (it is a character device)");
  EXPECT_NE(errorOf([] { readTextFile("/dev/urandom"); }), "");
  const std::string fifo = file("fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(errorOf([&] { readTextFile(fifo); }),
            fifo + ": cannot read: not a regular file (it is a FIFO)");
  EXPECT_EQ(errorOf([] { readTextFile(""); }), ": cannot read: no file name");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
}

TEST_F(ReadTextFileLimits, AtomicWritesRefuseDevicesAndFifos) {
  // The rename would replace /dev/null by a regular file (as root).
  EXPECT_EQ(errorOf([] { writeFileAtomically("/dev/null", std::string("x")); }),
            "/dev/null: cannot write: not a regular file (it is a character device)");
  const std::string fifo = file("fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(errorOf([&] { writeFileAtomically(fifo, std::string("x")); }), "");
  EXPECT_TRUE(fs::is_fifo(fifo));
}

TEST_F(ReadTextFileLimits, RefusesAFileAboveItsLimitAndReadsOneAtIt) {
  const std::string path = file("f.txt");
  std::ofstream(path) << std::string(100, 'x');
  EXPECT_EQ(readTextFile(path, 100).size(), 100u);
  EXPECT_EQ(
      errorOf([&] { readTextFile(path, 99); }),
      path + ": cannot read: 100 bytes, more than the limit of 99 bytes for this kind of file");
  EXPECT_EQ(readTextFile("/proc/self/stat").empty(), false);  // size 0 in stat, read to its end
}

}  // namespace
}  // namespace baustelle
