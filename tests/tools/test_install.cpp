// The command-line install: `cmake --install BUILD --prefix TMP --component lazo_cli`
// puts lazo, lazo-board, the bundled data, the bash completion and the man page in place; the
// man page renders, lists for every command exactly the options `lazo CMD --help` lists (both
// parsed), the completion script completes commands, options and choices in bash, and the
// installed lazo runs from the prefix with the installed data.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tools/cli_runner.hpp"

namespace fs = std::filesystem;

namespace {

struct Shell {
  int rc = -1;
  std::string out;
};

// sh -c CMD, stdout captured (stderr into it too when asked).
Shell sh(const std::string& cmd) {
  Shell r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
  return r;
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> v;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

class Install : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    prefix_ = new std::string(::testing::TempDir() + "lazo_install_" + std::to_string(::getpid()));
    fs::remove_all(*prefix_);
    const Shell r = sh(std::string(LAZO_CMAKE_COMMAND) + " --install " + quote(LAZO_BINARY_DIR) +
                       " --prefix " + quote(*prefix_) + " --component lazo_cli 2>&1");
    install_rc_ = r.rc;
    *install_log_ = r.out;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*prefix_);
    delete prefix_;
  }
  void SetUp() override { ASSERT_EQ(install_rc_, 0) << *install_log_; }
  static std::string at(const std::string& rel) { return *prefix_ + "/" + rel; }
  static std::string* prefix_;
  static int install_rc_;
  static std::string* install_log_;
};
std::string* Install::prefix_ = nullptr;
int Install::install_rc_ = -1;
std::string* Install::install_log_ = new std::string;

// The commands of `lazo --help` and, per command, the option names and positionals of
// `lazo CMD --help`.
std::vector<std::string> commands_of_help(const std::string& lazo) {
  std::vector<std::string> v;
  bool in = false;
  for (const std::string& l : lines(sh(lazo + " --help").out)) {
    if (l.rfind("Subcommands:", 0) == 0) in = true;
    else if (in && l.size() > 2 && l[0] == ' ' && l[2] != ' ')
      v.push_back(l.substr(2, l.find(' ', 2) - 2));
  }
  return v;
}

std::set<std::string> options_of_help(const std::string& lazo, const std::string& cmd) {
  std::set<std::string> v;
  std::string section;
  for (const std::string& l : lines(sh(lazo + " " + cmd + " --help").out)) {
    if (!l.empty() && l[0] != ' ') {
      section = l;
      continue;
    }
    if (l.size() < 3 || l[0] != ' ' || l[1] != ' ' || l[2] == ' ') continue;
    const std::string first = l.substr(2, l.find(' ', 2) - 2);
    if (section.rfind("Positionals:", 0) == 0) {
      v.insert(first);
    } else if (section.rfind("Options:", 0) == 0) {
      std::stringstream ss(first);
      for (std::string n; std::getline(ss, n, ',');) v.insert(n);
    }
  }
  return v;
}

// The same from the man page's roff source: per ".SS "lazo CMD ..."" section, the names in the
// line after each ".TP" (\fB--name\fR, or ".I positional").
std::map<std::string, std::set<std::string>> options_of_man(const std::string& roff) {
  std::map<std::string, std::set<std::string>> m;
  std::string cmd;
  bool after_tp = false;
  const std::regex bold(R"(\\fB([^\\]+)\\fR)");
  for (const std::string& raw : lines(roff)) {
    std::string l;  // "\-" unescaped
    for (std::size_t i = 0; i < raw.size(); ++i) {
      if (raw[i] == '\\' && i + 1 < raw.size() && raw[i + 1] == '-') continue;
      l += raw[i];
    }
    if (l.rfind(".SS \"lazo ", 0) == 0) {
      cmd = l.substr(10, l.find(' ', 10) - 10);
      m[cmd];
      after_tp = false;
      continue;
    }
    if (l.rfind(".SH", 0) == 0) cmd.clear();
    if (cmd.empty()) continue;
    if (l == ".TP") {
      after_tp = true;
      continue;
    }
    if (!after_tp) continue;
    after_tp = false;
    if (l.rfind(".I ", 0) == 0) {
      m[cmd].insert(l.substr(3));
      continue;
    }
    for (std::sregex_iterator it(l.begin(), l.end(), bold), end; it != end; ++it)
      m[cmd].insert((*it)[1].str());
  }
  return m;
}

TEST_F(Install, PutsEveryFileInPlace) {
  for (const char* f :
       {"bin/lazo", "share/man/man1/lazo.1", "share/bash-completion/completions/lazo",
        "share/lazo/reference.tle", "share/lazo/lazo.toml", "share/lazo/mounts.toml",
        "share/lazo/dp-age.csv", "share/lazo/README.md"})
    EXPECT_TRUE(fs::is_regular_file(at(f))) << f << "\n" << *install_log_;
  if (LAZO_HAS_BOARD) {
    EXPECT_TRUE(fs::is_regular_file(at("bin/lazo-board"))) << *install_log_;
  }
  EXPECT_EQ(lazo::test::slurp(at("share/lazo/reference.tle")),
            lazo::test::slurp(std::string(LAZO_SOURCE_DIR) + "/data/reference.tle"));
}

TEST_F(Install, ManPageRendersAndMatchesEveryCommandsHelp) {
  const std::string man = at("share/man/man1/lazo.1");
  const std::string roff = lazo::test::slurp(man);
  ASSERT_NE(roff.find(".TH LAZO 1"), std::string::npos);
  for (const char* s : {".SH NAME", ".SH SYNOPSIS", ".SH DESCRIPTION", ".SH COMMANDS",
                        ".SH EXIT STATUS", ".SH FILES"})
    EXPECT_NE(roff.find(s), std::string::npos) << s;
  if (sh("command -v groff >/dev/null").rc == 0) {
    const Shell g = sh("groff -man -Tutf8 -ww -z " + quote(man) + " 2>&1");
    EXPECT_EQ(g.rc, 0);
    EXPECT_EQ(g.out, "") << "groff warnings";
  }
  if (sh("command -v man >/dev/null").rc == 0) {
    const Shell r = sh("MANWIDTH=100 MAN_KEEP_FORMATTING= man -l " + quote(man) + " 2>&1");
    EXPECT_EQ(r.rc, 0) << r.out;
    EXPECT_NE(r.out.find("lazo - open-loop satellite tracking"), std::string::npos)
        << r.out.substr(0, 2000);
    EXPECT_NE(r.out.find("lazo passes [OPTIONS]"), std::string::npos);
    EXPECT_NE(r.out.find("--elements"), std::string::npos);
  }
  // Every command of `lazo --help` has a section listing exactly what its --help lists.
  const std::string lazo = quote(at("bin/lazo"));
  const auto per_command = options_of_man(roff);
  const auto commands = commands_of_help(lazo);
  ASSERT_GE(commands.size(), 14u);
  for (const std::string& c : commands) {
    const std::set<std::string> help = options_of_help(lazo, c);
    ASSERT_TRUE(per_command.count(c)) << "no section for " << c;
    EXPECT_GE(help.size(), 2u) << c;
    EXPECT_EQ(per_command.at(c), help) << c;
  }
  EXPECT_EQ(per_command.size(), commands.size());
}

TEST_F(Install, BashCompletionCompletesCommandsOptionsAndChoices) {
  const std::string script = at("share/bash-completion/completions/lazo");
  // Completions for COMP_WORDS = words, the cursor on the last one, through the function
  // `complete -p lazo` names.
  const auto complete = [&](const std::string& words) {
    const std::string prog =
        "source " + quote(script) +
        " && spec=$(complete -p lazo) && fn=${spec##*-F } && fn=${fn%% *} && COMP_WORDS=(" + words +
        ") && COMP_CWORD=$(( ${#COMP_WORDS[@]} - 1 )) && $fn lazo \"${COMP_WORDS[COMP_CWORD]}\" "
        "\"${COMP_WORDS[COMP_CWORD-1]}\" && printf '%s\\n' \"${COMPREPLY[@]}\"";
    return sh("bash --norc --noprofile -c " + quote(prog) + " 2>&1");
  };
  const Shell spec = sh("bash --norc --noprofile -c " +
                        quote("source " + quote(script) + " && complete -p lazo") + " 2>&1");
  EXPECT_EQ(spec.rc, 0) << spec.out;
  EXPECT_NE(spec.out.find("-F _lazo"), std::string::npos) << spec.out;
  Shell r = complete("lazo pa");
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_EQ(r.out, "passes\n");
  r = complete("lazo passes --el");
  EXPECT_EQ(r.out, "--elements\n");
  r = complete("lazo next --");
  EXPECT_NE(r.out.find("--within\n"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("--hours\n"), std::string::npos) << "next does not take --hours: " << r.out;
  r = complete("lazo passes --format ''");
  EXPECT_EQ(r.out, "table\ncsv\njson\n");
  r = complete("lazo board s");
  EXPECT_NE(r.out.find("status"), std::string::npos) << r.out;
}

TEST_F(Install, InstalledLazoRunsFromThePrefixWithTheInstalledData) {
  const std::string in_prefix = "cd " + quote(*prefix_) + " && ";
  Shell r = sh(in_prefix +
               "bin/lazo passes --elements share/lazo/reference.tle --sat iss --station unsam "
               "--config share/lazo/lazo.toml "
               "--from 2022-08-22T00:00:00Z --hours 12 --format csv 2>&1");
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("ISS (ZARYA)"), std::string::npos) << r.out;
  r = sh(in_prefix +
         "bin/lazo plan --elements share/lazo/reference.tle --sat iss --station unsam --config "
         "share/lazo/lazo.toml "
         "--pass-at 2022-08-22T19:45:00Z --mount share/lazo/mounts.toml --dut1 -0.0214 -o iss.lzp "
         "2>&1 && bin/lazo plan-info iss.lzp");
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("25544"), std::string::npos) << r.out;
  if (LAZO_HAS_BOARD) {
    r = sh(in_prefix + "bin/lazo-board --no-such-option 2>&1");
    EXPECT_EQ(r.rc, 2) << r.out;
    EXPECT_EQ(r.out.rfind("lazo-board: ", 0), 0u) << r.out;
  }
}

}  // namespace
