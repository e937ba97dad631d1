#pragma once
// Renamed flags stay readable under their old name, hidden from --help (CLI.md: "do not
// rename what is here without keeping the old name working").
#include <string>

#include <CLI/CLI.hpp>

namespace probgrasp::cli {

/// Adds `old_name` as a hidden alias of the option bound to `value` (same variable, same
/// range); its errors name it, since CLI11 leaves a hidden option's name out of them.
template <class T>
void addHiddenAlias(CLI::App* sub, const std::string& old_name, const std::string& new_name, T& value,
                    CLI::Validator range) {
  sub->add_option(old_name, value)
      ->check(CLI::Validator(
          [range, old_name, new_name](std::string& text) mutable -> std::string {
            const std::string why = range(text);
            return why.empty() ? why : old_name + " (old name of " + new_name + "): " + why;
          },
          ""))
      ->group("");
}

}  // namespace probgrasp::cli
