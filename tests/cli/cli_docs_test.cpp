// docs/cli.md against the executable's --help: for every command that `lucent --help` lists, the page
// has a section "## lucent CMD" naming each long option of `lucent CMD --help` as `--name` in
// backticks, and every option the section names (in backticks, or on an example line that runs
// `lucent CMD`) exists in that command's --help. The top-level options live under "## lucent".
//
// How it fails: DocsCheck.FindsMissingStaleAndUnknown runs the same check on in-memory help and pages
// with an option left out, an option that does not exist, a command without a section and a section
// for no command, and requires each to be reported.
#include <gtest/gtest.h>

#include "cli_fixture.hpp"

#include <cstdio>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using lucent::test::quote;
using lucent::test::read_bytes;

using Options = std::set<std::string>;

// The long options of a --help text: lines of the options list that start with "--name" or "-x,--name".
Options help_options(const std::string& help) {
  static const std::regex line(R"(^\s+(?:-[A-Za-z],)?--([A-Za-z0-9][A-Za-z0-9-]*))");
  Options out;
  std::istringstream in(help);
  for (std::string l; std::getline(in, l);) {
    std::smatch m;
    if (std::regex_search(l, m, line)) out.insert("--" + m[1].str());
  }
  return out;
}

// The commands of `lucent --help`: the lines under "Subcommands:".
std::vector<std::string> help_commands(const std::string& help) {
  static const std::regex line(R"(^\s+([a-z][a-z0-9-]*)\s)");
  std::vector<std::string> out;
  std::istringstream in(help);
  bool in_list = false;
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("Subcommands:", 0) == 0) {
      in_list = true;
      continue;
    }
    std::smatch m;
    if (in_list && std::regex_search(l, m, line)) out.push_back(m[1].str());
  }
  return out;
}

// The sections "## lucent" and "## lucent CMD" of the page, by command ("" for the top level): the
// text from the heading to the next level-2 heading.
std::map<std::string, std::string> doc_sections(const std::string& doc) {
  static const std::regex heading(R"(^## lucent(?: ([a-z][a-z0-9-]*))?\s*$)");
  std::map<std::string, std::string> out;
  std::istringstream in(doc);
  std::string* current = nullptr;
  for (std::string l; std::getline(in, l);) {
    std::smatch m;
    if (std::regex_match(l, m, heading)) {
      current = &out[m[1].str()];
      continue;
    }
    if (l.rfind("## ", 0) == 0) current = nullptr;
    if (current) *current += l + "\n";
  }
  return out;
}

// The options a section names: backtick spans that start with "--name", and, inside ``` blocks, the
// "--name" words of example lines that run `lucent CMD` (lines continued with a backslash joined).
Options doc_options(const std::string& section, const std::string& command) {
  static const std::regex span(R"(`(--[A-Za-z0-9][A-Za-z0-9-]*)(?:[ =][^`]*)?`)");
  static const std::regex word(R"((?:^|\s)(--[A-Za-z0-9][A-Za-z0-9-]*))");
  Options out;
  std::istringstream in(section);
  bool in_code = false;
  std::string joined;
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("```", 0) == 0) {
      in_code = !in_code;
      continue;
    }
    if (!in_code) {
      for (std::sregex_iterator it(l.begin(), l.end(), span), end; it != end; ++it)
        out.insert((*it)[1].str());
      continue;
    }
    if (!l.empty() && l.back() == '\\') {
      joined += l.substr(0, l.size() - 1) + " ";
      continue;
    }
    joined += l;
    const std::string runs = "lucent " + (command.empty() ? std::string() : command + " ");
    if (joined.find(runs) != std::string::npos)
      for (std::sregex_iterator it(joined.begin(), joined.end(), word), end; it != end; ++it)
        out.insert((*it)[1].str());
    joined.clear();
  }
  return out;
}

// Every disagreement between the help texts (by command, "" for the top level) and the page, one line
// each; empty when they agree.
std::vector<std::string> check_docs(const std::map<std::string, std::string>& help_by_command,
                                    const std::string& doc) {
  std::vector<std::string> problems;
  const auto sections = doc_sections(doc);
  for (const auto& [command, help] : help_by_command) {
    const std::string title = "## lucent" + (command.empty() ? "" : " " + command);
    const auto s = sections.find(command);
    if (s == sections.end()) {
      problems.push_back("docs/cli.md has no section \"" + title + "\"");
      continue;
    }
    const Options in_help = help_options(help);
    const Options in_doc = doc_options(s->second, command);
    for (const std::string& o : in_help)
      if (!in_doc.count(o)) problems.push_back(title + ": `" + o + "` is in --help but not documented");
    for (const std::string& o : in_doc)
      if (!in_help.count(o)) problems.push_back(title + ": `" + o + "` is documented but not in --help");
  }
  for (const auto& [command, text] : sections)
    if (!help_by_command.count(command))
      problems.push_back("docs/cli.md has a section \"## lucent " + command +
                         "\" for a command `lucent --help` does not list");
  return problems;
}

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

class CliDocs : public lucent::test::LucentExeTest {
 protected:
  // stdout of `lucent args`, which must exit 0.
  std::string help(const std::string& args) {
    const fs::path out = dir_ / "help.txt";
    const std::string cmd = quote(exe_) + " " + args + " >" + quote(out.string()) + " 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return read_bytes(out);
  }
};

TEST_F(CliDocs, EveryOptionOfEveryCommandIsDocumentedAndNoOther) {
  const fs::path page = fs::path(LUCENT_SOURCE_DIR) / "docs" / "cli.md";
  ASSERT_TRUE(fs::exists(page)) << page << " is missing";
  const std::string top = help("--help");
  const std::vector<std::string> commands = help_commands(top);
  ASSERT_GE(commands.size(), 7u) << "lucent --help lists too few commands:\n" << top;
  std::map<std::string, std::string> help_by_command{{"", top}};
  for (const std::string& c : commands) {
    help_by_command[c] = help(quote(c) + " --help");
    EXPECT_GE(help_options(help_by_command[c]).size(), 2u)
        << "no options parsed from lucent " << c << " --help";
  }
  const std::vector<std::string> problems = check_docs(help_by_command, read_bytes(page));
  EXPECT_TRUE(problems.empty()) << page << " and --help disagree:\n" << join(problems);
}

TEST(DocsCheck, FindsMissingStaleAndUnknown) {
  const std::map<std::string, std::string> help{
      {"", "Options:\n  -h,--help  help\n  --version  version\n"},
      {"build", "Options:\n  -h,--help  help\n  -o,--output TEXT REQUIRED  out\n  --seed UINT=1  seed\n"},
      {"info", "Options:\n  -h,--help  help\n  --json  json\n"}};
  const std::string good =
      "# x\n## lucent\n`--help`, `--version`\n## lucent build\n| `--help` | `--output FILE` | `--seed S` |\n"
      "```sh\nbuild/lucent build in.json -o out.lbsp --seed 2\n```\n## lucent info\n`--help` `--json`\n"
      "## Other\n`--anything` outside a command's section is not checked\n";
  EXPECT_TRUE(check_docs(help, good).empty()) << join(check_docs(help, good));

  // An option of --help left out.
  std::string missing = good;
  missing.replace(missing.find("`--seed S`"), 10, "seed");
  missing.replace(missing.find("--seed 2"), 8, "");
  const auto p1 = check_docs(help, missing);
  ASSERT_EQ(p1.size(), 1u) << join(p1);
  EXPECT_NE(p1[0].find("`--seed` is in --help but not documented"), std::string::npos) << p1[0];

  // A documented option that does not exist, in prose and in an example.
  std::string stale = good;
  stale.replace(stale.find("`--seed S`"), 10, "`--seed S` `--seeds`");
  stale.replace(stale.find("--seed 2"), 8, "--seed 2 --jobs 4");
  const auto p2 = check_docs(help, stale);
  ASSERT_EQ(p2.size(), 2u) << join(p2);
  EXPECT_NE(join(p2).find("`--seeds` is documented but not in --help"), std::string::npos) << join(p2);
  EXPECT_NE(join(p2).find("`--jobs` is documented but not in --help"), std::string::npos) << join(p2);

  // A command without a section, and a section for no command.
  std::string renamed = good;
  renamed.replace(renamed.find("## lucent info"), 14, "## lucent inspect");
  const auto p3 = check_docs(help, renamed);
  ASSERT_EQ(p3.size(), 2u) << join(p3);
  EXPECT_NE(join(p3).find("no section \"## lucent info\""), std::string::npos) << join(p3);
  EXPECT_NE(join(p3).find("\"## lucent inspect\" for a command"), std::string::npos) << join(p3);
}

TEST(DocsCheck, ParsesTheHelpLayout) {
  const std::string help =
      "Usage: lucent order [OPTIONS] FILE\n\nPositionals:\n  FILE TEXT REQUIRED  .lbsp file\n\nOptions:\n"
      "  -h,--help                   Print this help message and exit\n"
      "  --eye TEXT Excludes: --ortho\n                              eye point X,Y,Z\n"
      "  --split-weight FLOAT:NONNEGATIVE=12\n                              weight\n";
  EXPECT_EQ(help_options(help), (Options{"--help", "--eye", "--split-weight"}));
  EXPECT_EQ(help_commands("Subcommands:\n  build   the BSP\n  info    the header\n"),
            (std::vector<std::string>{"build", "info"}));
}

}  // namespace
