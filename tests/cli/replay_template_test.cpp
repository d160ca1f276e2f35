// The replay page template: its placeholders, and nothing that reaches the network.
#include "replay_template.hpp"

#include <doctest/doctest.h>

#include <string>

using namespace salsa::cli;

namespace {

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("the template has two title placeholders and one data placeholder, data before the script") {
  const std::string t = replay_template();
  CHECK(count(t, "@@SALSA_TITLE@@") == 2);
  CHECK(count(t, "@@SALSA_DATA@@") == 1);
  CHECK(t.rfind("<!DOCTYPE html>", 0) == 0);
  const std::size_t data =
      t.find("<script id=\"salsa-data\" type=\"application/json\">@@SALSA_DATA@@</script>");
  REQUIRE(data != std::string::npos);
  CHECK(t.find("\"use strict\"") > data);
  CHECK(t.find("</html>") != std::string::npos);
}

TEST_CASE("the template loads nothing: no URL, no external script, style, font or request") {
  const std::string t = replay_template();
  for (const char* banned : {"http://", "https://", "//cdn", "<link", " src=", "@import", "url(", "fetch(",
                             "XMLHttpRequest", "import(", "WebSocket", "navigator.sendBeacon"})
    CHECK_MESSAGE(count(t, banned) == 0, banned);
}
