// SPDX-License-Identifier: Apache-2.0
// The page embedded into shoal-view is the one in agents/view/web: every
// file, byte for byte, under its URL path with its content type.
#include "page_files.hpp"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in.good());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// URL path of a file of web/: "/" for index.html.
std::string UrlPath(const fs::path& relative) {
  const std::string p = relative.generic_string();
  return p == "index.html" ? "/" : "/" + p;
}

}  // namespace

TEST_CASE("page: the entry points with their content types") {
  const auto files = shoal::view::PageFiles();
  REQUIRE(files.count("/") == 1);
  REQUIRE(files.count("/view.js") == 1);
  REQUIRE(files.count("/view.css") == 1);
  CHECK(files.at("/").first == "text/html; charset=utf-8");
  CHECK(files.at("/view.js").first == "text/javascript; charset=utf-8");
  CHECK(files.at("/view.css").first == "text/css; charset=utf-8");
  CHECK(files.at("/").second.find("<script src=\"view.js\"></script>") != std::string::npos);
  CHECK(files.count("/index.html") == 0);
}

TEST_CASE("page: every file of web/ embedded byte for byte, and nothing else") {
  const fs::path web = SHOAL_VIEW_WEB_DIR;
  const auto files = shoal::view::PageFiles();
  std::set<std::string> on_disk;
  for (const auto& entry : fs::recursive_directory_iterator(web)) {
    if (!entry.is_regular_file()) continue;
    const std::string url = UrlPath(fs::relative(entry.path(), web));
    on_disk.insert(url);
    INFO(entry.path().string() << " as " << url
                               << " (every file of web/ must be listed in "
                                  "SHOAL_VIEW_PAGE_FILES, agents/view/CMakeLists.txt)");
    REQUIRE(files.count(url) == 1);
    CHECK(files.at(url).second == ReadFile(entry.path()));
    CHECK_FALSE(files.at(url).second.empty());
  }
  for (const auto& [url, file] : files) {
    INFO(url << " is embedded but is no file of " << web.string());
    CHECK(on_disk.count(url) == 1);
  }
}
