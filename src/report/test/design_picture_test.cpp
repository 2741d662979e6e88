#include "report/design_picture.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "design/generate.hpp"
#include "report/test/text_count.hpp"

namespace baustelle {
namespace {

using test::count;

/// The text of the group <g id="id"> ... up to its closing tag (groups are not nested inside).
std::string group(const std::string& svg, const std::string& id) {
  const size_t begin = svg.find("<g id=\"" + id + "\">");
  EXPECT_NE(begin, std::string::npos) << id;
  return svg.substr(begin, svg.find("</g>", begin) - begin);
}

TEST(DesignPicture, DrawsExactlyTheVisibleFacesOfAWall) {
  // 6 courses (3 of 8 bricks, 3 of 9 parts). Faces covered by neighbours are not drawn.
  const Design wall = generateDesign("wall");
  const std::string svg = designSvg(wall);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_EQ(count(svg, "<g"), count(svg, "</g>"));
  EXPECT_NE(svg.find("wall \u2013 51 parts"), std::string::npos);
  EXPECT_NE(svg.find("ground part (8)"), std::string::npos);
  // Plan: only the top faces of the top course (9 parts) face up and are uncovered.
  EXPECT_EQ(count(group(svg, "plan"), "<polygon"), 9);
  // Oblique, seen from (+x, -y, +z): all 51 front faces, 9 top faces, 6 end faces at +x.
  EXPECT_EQ(count(group(svg, "oblique"), "<polygon"), 51 + 9 + 6);
}

TEST(DesignPicture, ColoursByValueAndChecksThem) {
  const Design tower = generateDesign("tower", {{"levels", 4}});
  DesignPictureOptions options;
  for (int i = 0; i < tower.size(); ++i) options.part_values.push_back(i / (tower.size() - 1.0));
  options.title = "order <&> \"test\"";
  const std::string svg = designSvg(tower, options);
  EXPECT_NE(svg.find("order &lt;&amp;&gt; &quot;test&quot;"), std::string::npos);
  EXPECT_NE(svg.find("placement order: first"), std::string::npos);
  options.part_values.pop_back();
  EXPECT_THROW(designSvg(tower, options), std::invalid_argument);
  options.part_values.push_back(1.5);
  EXPECT_THROW(designSvg(tower, options), std::invalid_argument);
}

TEST(DesignPicture, WritesAtomicallyAndReportsBadPaths) {
  const Design arch = generateDesign("arch");
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("baustelle_picture_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "arch.svg").string();
  writeDesignSvg(arch, path);
  writeDesignSvg(arch, path);  // overwrites
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), designSvg(arch));
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    files += entry.is_regular_file();
  EXPECT_EQ(files, 1);  // no temporary left behind
  const std::string bad = (dir / "missing" / "arch.svg").string();
  try {
    writeDesignSvg(arch, bad);
    FAIL() << "no error for a missing directory";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), bad);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace baustelle
