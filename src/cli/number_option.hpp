#pragma once
// The one number type of the CLI's options: every numeric option is added through addNumber or
// addInteger, which parse the text themselves (decimal only: no "nan", "inf", hex or octal),
// refuse what is not finite or outside the option's interval, and say so in one short line:
//   --mu: 'nan' is not a finite number
//   --max-step: 1e-09 is not in [0.001, 1]
//   --seed: -1 is not in [0, 18446744073709551615]
// (exit code 2, as every usage error). Bounds keep the time and memory of a run finite; the
// planner's options are checked once more by planner::validate, which also reads them from plans.

#include <CLI/CLI.hpp>

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

namespace baustelle::cli {

/// The values an option accepts: [lo, hi], an end open when its flag says so.
struct Interval {
  double lo = -std::numeric_limits<double>::max();
  double hi = std::numeric_limits<double>::max();
  bool lo_open = false, hi_open = false;

  static Interval closed(double lo, double hi) { return {lo, hi, false, false}; }
  /// (lo, hi]
  static Interval aboveUpTo(double lo, double hi) { return {lo, hi, true, false}; }
  /// Any finite number.
  static Interval finite() { return {}; }
  bool contains(double v) const;
  /// "[0, 1]", "(0, 1e+06]"; "finite" for finite().
  std::string text() const;
};

/// text as a finite decimal number in range; nullopt with the reason in problem otherwise.
std::optional<double> parseNumber(std::string_view text, const Interval& range,
                                  std::string& problem);
/// text as a whole decimal number in [lo, hi]; nullopt with the reason in problem otherwise.
std::optional<long long> parseSigned(std::string_view text, long long lo, long long hi,
                                     std::string& problem);
std::optional<std::uint64_t> parseUnsigned(std::string_view text, std::uint64_t lo,
                                           std::uint64_t hi, std::string& problem);

/// Adds option name (e.g. "--mu") storing a finite number in range into value (whose current
/// value is the default shown by --help).
CLI::Option* addNumber(CLI::App* cmd, const std::string& name, double& value,
                       const std::string& help, const Interval& range);

/// Adds option name taking two numbers (e.g. "--robustness-error MM DEG"), each finite and in its
/// interval.
CLI::Option* addNumberPair(CLI::App* cmd, const std::string& name, std::array<double, 2>& value,
                           const std::string& help, const Interval& first, const Interval& second);

/// The same for whole numbers: int, long, std::size_t, std::uint64_t (default range: the type's).
template <typename T>
CLI::Option* addInteger(CLI::App* cmd, const std::string& name, T& value, const std::string& help,
                        T lo = std::numeric_limits<T>::lowest(),
                        T hi = std::numeric_limits<T>::max()) {
  static_assert(std::numeric_limits<T>::is_integer);
  auto* option = cmd->add_option_function<std::string>(
      name,
      [&value, name, lo, hi](const std::string& text) {
        std::string problem;
        if constexpr (std::is_signed_v<T>) {
          const auto v = parseSigned(text, lo, hi, problem);
          if (!v) throw CLI::ValidationError(name, problem);
          value = static_cast<T>(*v);
        } else {
          const auto v = parseUnsigned(text, lo, hi, problem);
          if (!v) throw CLI::ValidationError(name, problem);
          value = static_cast<T>(*v);
        }
      },
      help);
  option->type_name("INT");
  option->default_str(std::to_string(value));
  return option;
}

}  // namespace baustelle::cli
