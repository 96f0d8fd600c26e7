// What every verb shares: CLI11 parsing with errors that name the option and
// exit code 2 for usage errors, number validators with the words the old
// hand-written parsers used, comma lists.
#pragma once

#include <cmath>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace vacgrasp::cli {

// A mistake on the command line: the verb prints it with a hint and exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Parses `args` (the words after the verb) into `app`. Returns false when
// --help was given (the help of the selected sub-command is then on `out`).
// Throws UsageError naming the option: "--rate: expected a number > 0, got
// 'fast'", "unknown option '--bogus'". `--opt value` and `--opt=value` both work.
inline bool parse_args(CLI::App& app, const std::vector<std::string>& args, std::ostream& out) {
  // "usage: vacgrasp VERB ..." as the verbs always printed it (tests and scripts look for it).
  app.get_formatter()->label("Usage", "usage");
  // Extras are reported by us, in one wording for every verb.
  app.allow_extras();
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) sub->allow_extras();
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 consumes from the back
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    out << app.help();
    return false;
  } catch (const CLI::CallForAllHelp&) {
    out << app.help("", CLI::AppFormatMode::All);
    return false;
  } catch (const CLI::ParseError& e) {
    throw UsageError(e.what());
  }
  std::vector<const CLI::App*> parsed{&app};
  for (const CLI::App* sub : app.get_subcommands()) parsed.push_back(sub);
  for (const CLI::App* a : parsed) {
    for (const std::string& x : a->remaining()) {
      if (x.size() > 1 && x[0] == '-') throw UsageError("unknown option '" + x + "'");
      throw UsageError("unexpected argument '" + x + "'");
    }
  }
  return true;
}

// Whether `name` is one of app's sub-commands (to name an unknown one ourselves).
inline bool has_subcommand(CLI::App& app, const std::string& name) {
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    if (sub->get_name() == name) return true;
  return false;
}

// "vacgrasp VERB: MESSAGE" and where the options are; the exit code 2.
inline int usage_error(std::ostream& err, const std::string& verb, std::string message) {
  if (message.rfind(verb + ": ", 0) == 0) message.erase(0, verb.size() + 2);  // "record: give topic names or --all"
  err << "vacgrasp " << verb << ": " << message << "\n(vacgrasp " << verb << " --help lists the options)\n";
  return 2;
}

// A number `> min` (strict) or `>= min`, in the words the tests and docs use:
// "expected a number > 0, got 'fast'" (CLI11 prefixes the option name).
inline CLI::Validator number_at_least(double min, bool strict = false) {
  std::ostringstream bound;
  bound << (strict ? "> " : ">= ") << min;
  const std::string words = bound.str();
  return CLI::Validator(
      [min, strict, words](std::string& text) -> std::string {
        try {
          std::size_t used = 0;
          const double v = std::stod(text, &used);
          if (used == text.size() && std::isfinite(v) && (strict ? v > min : v >= min)) return {};
        } catch (const std::logic_error&) {
        }
        return "expected a number " + words + ", got '" + text + "'";
      },
      "NUMBER " + words);
}

// One of the listed words: "expected ipopt or lp, got 'cplex'".
inline CLI::Validator one_of(const std::vector<std::string>& words) {
  std::string list;
  for (std::size_t i = 0; i < words.size(); ++i)
    list += (i == 0 ? "" : i + 1 == words.size() ? " or " : ", ") + words[i];
  std::string name;
  for (const auto& w : words) name += (name.empty() ? "" : "|") + w;
  return CLI::Validator(
      [words, list](std::string& text) -> std::string {
        for (const auto& w : words)
          if (text == w) return {};
        return "expected " + list + ", got '" + text + "'";
      },
      name);
}

// "a,b,,c" -> {a, b, c}
inline std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

inline std::vector<std::string> split_commas(const std::vector<std::string>& lists) {
  std::vector<std::string> out;
  for (const auto& l : lists)
    for (auto& item : split_commas(l)) out.push_back(std::move(item));
  return out;
}

}  // namespace vacgrasp::cli
