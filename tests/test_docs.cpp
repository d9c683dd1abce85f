// The documentation names what the code has: docs/api.md lists every public header under
// include/trunkfes/ and no header that is not there.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>

#include "test_support.hpp"

namespace trunkfes {
namespace {

TEST(Docs, ApiListsEveryPublicHeaderAndNoOther) {
  const std::filesystem::path root = std::filesystem::path(TRUNKFES_SOURCE_DIR) / "include" / "trunkfes";
  std::set<std::string> headers;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root))
    if (e.is_regular_file() && e.path().extension() == ".hpp")
      headers.insert(std::filesystem::relative(e.path(), root).generic_string());
  ASSERT_GT(headers.size(), 40u);
  const std::string api = test::read_text(std::filesystem::path(TRUNKFES_SOURCE_DIR) / "docs" / "api.md");
  // A header is listed as a table row's first cell: | `stage/name.hpp` |
  std::set<std::string> listed;
  const std::regex row(R"(\n\| `([a-z_]+/[a-z_0-9]+\.hpp)` \|)");
  for (auto it = std::sregex_iterator(api.begin(), api.end(), row); it != std::sregex_iterator(); ++it) listed.insert((*it)[1]);
  for (const std::string& h : headers) EXPECT_TRUE(listed.count(h)) << "docs/api.md does not list " << h;
  for (const std::string& h : listed) EXPECT_TRUE(headers.count(h)) << "docs/api.md lists " << h << ", which is not a header";
}

}  // namespace
}  // namespace trunkfes
