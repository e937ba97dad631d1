#pragma once
// Internal helpers shared by the readers: whole-file reads, JSON and YAML loading with
// errors that name the file, numeric formatting that round-trips.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "probgrasp/core/transform.hpp"

namespace probgrasp::io::detail {

/// The file's bytes; DataError naming it when missing or unreadable.
std::string readTextFile(const std::filesystem::path& path, const std::string& what = "file");

/// Parses a JSON file; DataError naming the file (and the parser's byte position) on failure.
nlohmann::json readJsonFile(const std::filesystem::path& path);

/// Lines without trailing CR/whitespace; `#` comment lines and empty lines dropped when `skip_comments`.
std::vector<std::string> readLines(const std::filesystem::path& path, bool skip_comments);

/// Whitespace-separated numbers of a text file ("nan" and "inf" parse as such: the caller validates).
std::vector<double> readNumbers(const std::filesystem::path& path);

/// Parses a number token; DataError naming source/field when not a number.
double parseNumber(const std::string& token, const std::string& source, const std::string& field);

/// Natural ordering of names with an embedded number ("view_2" < "view_10").
bool naturalLess(const std::string& a, const std::string& b);

/// Files in `dir` whose names start with `prefix` and end with `suffix`, with the text in between
/// (must be a non-negative integer) parsed; sorted by that number.
std::vector<std::pair<long, std::filesystem::path>> numberedFiles(const std::filesystem::path& dir,
                                                                  const std::string& prefix, const std::string& suffix);

/// Transform with its translation multiplied by `scale` (unit conversion).
Transform scaleTranslation(const Transform& t, double scale);

}  // namespace probgrasp::io::detail
