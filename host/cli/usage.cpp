#include "usage.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <optional>

namespace lazo::cli {
namespace {

const Command* find_command(const std::vector<Command>& commands, const std::string& name) {
  for (const Command& c : commands)
    if (c.app->get_name() == name) return &c;
  return nullptr;
}

std::string command_list(const std::vector<Command>& commands) {
  std::string names;
  for (const Command& c : commands) names += (names.empty() ? "" : ", ") + c.app->get_name();
  return names;
}

// Optimal string alignment distance (adjacent transpositions count one edit).
std::size_t edit_distance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

bool looks_like_option(const std::string& t) {
  if (t.size() < 2 || t[0] != '-') return false;
  if (t[1] == '-') return t.size() > 2;
  return std::isalpha(static_cast<unsigned char>(t[1])) != 0;  // not "-5" or "-34.5,-58"
}

// The first option-looking word of argv[first..] that `sub` does not define, skipping the
// values of the options it does define (the word after an option that takes one, unless given
// as --opt=VALUE or -oVALUE). Stops at "--".
std::optional<std::string> first_unknown_option(const CLI::App* sub, int argc, char** argv,
                                                int first) {
  for (int i = first; i < argc; ++i) {
    const std::string t = argv[i];
    if (t == "--") break;
    if (!looks_like_option(t)) continue;
    const bool long_form = t[1] == '-';
    const std::string name = long_form ? t.substr(0, t.find('=')) : t.substr(0, 2);
    const CLI::Option* o = sub->get_option_no_throw(name);
    if (o == nullptr) return name;
    const bool value_attached = long_form ? t.find('=') != std::string::npos : t.size() > 2;
    if (o->get_expected_max() > 0 && !value_attached) ++i;
  }
  return std::nullopt;
}

// The option of sub whose name appears in text (the longest such name), or nullptr.
const CLI::Option* option_named_in(const CLI::App* sub, const std::string& text,
                                   std::string* name_out) {
  const CLI::Option* best = nullptr;
  std::string best_name;
  for (const CLI::Option* o : sub->get_options()) {
    std::vector<std::string> names = option_names(o);
    if (o->get_positional()) names.push_back(o->get_name());
    for (const std::string& n : names) {
      const std::size_t p = text.find(n);
      if (p == std::string::npos || n.size() <= best_name.size()) continue;
      const std::size_t end = p + n.size();
      // a whole word: not "--to" inside "--tolerance"
      if (end < text.size() &&
          (std::isalnum(static_cast<unsigned char>(text[end])) != 0 || text[end] == '-'))
        continue;
      best = o;
      best_name = n;
    }
  }
  if (name_out != nullptr) *name_out = best_name;
  return best;
}

// "{a,b,c}" in a CLI11 type name ("TEXT:{table,csv,json}") as "a, b or c"; "" when none.
std::string choices_of(const CLI::Option* o) {
  const std::string t = o->get_type_name();
  const auto l = t.find('{'), r = t.rfind('}');
  if (l == std::string::npos || r == std::string::npos || r < l) return "";
  std::vector<std::string> v;
  std::string cur;
  for (std::size_t i = l + 1; i < r; ++i) {
    if (t[i] == ',') {
      v.push_back(cur);
      cur.clear();
    } else {
      cur += t[i];
    }
  }
  v.push_back(cur);
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i)
    out += (i == 0 ? "" : i + 1 == v.size() ? " or " : ", ") + v[i];
  return out;
}

std::string what_it_expects(const CLI::Option* o) {
  const std::string t = o->get_type_name();
  if (t.rfind("INT", 0) == 0) return "a whole number";
  if (t.rfind("UINT", 0) == 0) return "a whole number >= 0";
  if (t.rfind("FLOAT", 0) == 0 || t.rfind("NUMBER", 0) == 0) return "a number";
  return "a valid value";
}

std::string last_value(const CLI::Option* o) {
  return o->results().empty() ? std::string() : o->results().back();
}

}  // namespace

std::vector<std::string> option_names(const CLI::Option* o) {
  std::vector<std::string> v;
  for (const std::string& s : o->get_snames()) v.push_back("-" + s);
  for (const std::string& l : o->get_lnames()) v.push_back("--" + l);
  return v;
}

std::vector<std::string> option_names(const CLI::App* sub) {
  std::vector<std::string> v;
  for (const CLI::Option* o : sub->get_options()) {
    const auto n = option_names(o);
    v.insert(v.end(), n.begin(), n.end());
  }
  return v;
}

std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::string::npos;
  std::vector<std::string> extending;
  for (const std::string& c : candidates) {
    if (c.size() > word.size() && c.compare(0, word.size(), word) == 0) extending.push_back(c);
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  const std::size_t core = word.size() - (word.rfind("--", 0) == 0  ? 2
                                          : word.rfind('-', 0) == 0 ? 1
                                                                    : 0);
  // A unique completion first ("--sta" is --station, not --sat), then the nearest by edits.
  if (extending.size() == 1 && core >= 2) return extending.front();
  const std::size_t allowed = std::clamp<std::size_t>(core / 3, 1, 3);  // "--to" is not "--eop"
  if (core >= 3 && best_d != std::string::npos && best_d > 0 && best_d <= allowed)
    return best;  // "-x" is not "-h"
  return "";
}

std::string command_problem(const CLI::App& app, const std::vector<Command>& commands, int argc,
                            char** argv) {
  if (argc < 2)
    return "lazo: no command given: lazo COMMAND [OPTIONS] (commands: " + command_list(commands) +
           "; see lazo --help)";
  const std::string first = argv[1];
  if (looks_like_option(first)) {
    if (app.get_option_no_throw(first.substr(0, first.find('='))) != nullptr) return "";
    std::vector<std::string> top = option_names(&app);
    const std::string near = nearest(first.substr(0, first.find('=')), top);
    return "lazo: unknown option " + first.substr(0, first.find('=')) +
           (near.empty() ? "" : " (did you mean " + near + "?)") +
           "; lazo COMMAND [OPTIONS] (commands: " + command_list(commands) + ")";
  }
  if (find_command(commands, first) != nullptr) return "";
  std::vector<std::string> names;
  for (const Command& c : commands) names.push_back(c.app->get_name());
  const std::string near = nearest(first, names);
  return "lazo: unknown command \"" + first + "\"" +
         (near.empty() ? "" : " (did you mean " + near + "?)") +
         " (commands: " + command_list(commands) + ")";
}

std::string parse_error_message(const CLI::App& app, const std::vector<Command>& commands, int argc,
                                char** argv, const CLI::ParseError& e) {
  const Command* c = argc > 1 ? find_command(commands, argv[1]) : nullptr;
  if (c == nullptr) {
    const std::string p = command_problem(app, commands, argc, argv);
    return p.empty() ? "lazo: the command line could not be read (see lazo --help)" : p;
  }
  const CLI::App* sub = c->app;
  const std::string cmd = sub->get_name();
  const std::string head = "lazo: " + cmd + ": ";
  const std::string help = " (see lazo " + cmd + " --help)";
  // An unknown option first: CLI11 reports a required option missing (the typo's intended
  // option) before the words it did not expect.
  if (const auto unknown = first_unknown_option(sub, argc, argv, 2)) {
    const std::string near = nearest(*unknown, option_names(sub));
    return head + "unknown option " + *unknown +
           (near.empty() ? help : " (did you mean " + near + "?)");
  }
  const std::string what = e.what();
  std::string name;
  const CLI::Option* o = option_named_in(sub, what, &name);
  if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr) {
    for (const CLI::Option* r : sub->get_options()) {
      if (!r->get_required() || r->count() > 0) continue;
      if (r->get_positional() && r->get_lnames().empty() && r->get_snames().empty())
        return head + "missing the " + r->get_name() + " argument" + help;
      return head + "missing required option " + option_names(r).back() + help;
    }
    return head + "missing a required option" + help;
  }
  if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) {
    const auto colon = what.find(": ");
    const std::string words = colon == std::string::npos ? std::string() : what.substr(colon + 2);
    const std::string first_word = words.substr(0, words.find(' '));
    return head + "unexpected argument \"" + first_word + "\"" + help;
  }
  if (dynamic_cast<const CLI::ConversionError*>(&e) != nullptr) {
    if (o == nullptr) return head + "a value could not be read" + help;
    if (o->get_expected_max() == 0) return head + name + " takes no value" + help;
    return head + name + ": \"" + last_value(o) + "\" is not " + what_it_expects(o) + help;
  }
  if (dynamic_cast<const CLI::ValidationError*>(&e) != nullptr) {
    if (o == nullptr) return head + "a value is not accepted" + help;
    const std::string choices = choices_of(o);
    if (!choices.empty()) return head + name + ": \"" + last_value(o) + "\" is not " + choices;
    const auto lb = what.find('['), rb = what.find(']');
    if (what.find("not in range") != std::string::npos && lb != std::string::npos &&
        rb != std::string::npos && lb < rb) {
      std::string range = what.substr(lb + 1, rb - lb - 1);
      const auto dash = range.find(" - ");
      if (dash != std::string::npos) range = range.substr(0, dash) + ".." + range.substr(dash + 3);
      return head + name + ": " + last_value(o) + " is outside " + range;
    }
    if (what.find("non-negative") != std::string::npos)
      return head + name + ": " + last_value(o) + " is negative";
    if (what.find("positive") != std::string::npos)
      return head + name + ": " + last_value(o) + " is not positive";
    return head + name + ": \"" + last_value(o) + "\" is not accepted" + help;
  }
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) != nullptr) {
    if (o == nullptr) return head + "an option is missing its value" + help;
    if (o->get_expected_max() == 0) return head + name + " takes no value" + help;
    // "... got N" / "... received N": N values for an option that takes fewer (given twice).
    std::size_t got = 0;
    for (const char* key : {"got ", "received "}) {
      const auto k = what.rfind(key);
      if (k != std::string::npos)
        got = std::strtoul(what.c_str() + k + std::strlen(key), nullptr, 10);
    }
    if (got > 0)
      return head + name + ": " + std::to_string(got) + " values given, it takes " +
             (o->get_expected_max() == 1 ? std::string("one")
                                         : std::to_string(o->get_expected_max())) +
             help;
    return head + name + " needs a value" + help;
  }
  if (dynamic_cast<const CLI::ExcludesError*>(&e) != nullptr ||
      dynamic_cast<const CLI::RequiresError*>(&e) != nullptr) {
    // "A excludes B" / "A requires B": both names, in lazo's words.
    const bool excludes = dynamic_cast<const CLI::ExcludesError*>(&e) != nullptr;
    const std::string verb = excludes ? " excludes " : " requires ";
    const auto v = what.find(verb);
    if (v != std::string::npos) {
      const std::string a = what.substr(0, v), b = what.substr(v + verb.size());
      return head + a +
             (excludes ? " excludes " + b + ": give one of them" : " needs " + b + " as well");
    }
    return head +
           (excludes ? "two options that exclude each other were given"
                     : "an option needs another one") +
           help;
  }
  // FileError, ConfigError, InvalidError, HorribleError, RuntimeError: not reachable with
  // lazo's definitions (no config files through CLI11, no unlimited positionals), worded anyway.
  return head + "the command line could not be read" + help;
}

}  // namespace lazo::cli
