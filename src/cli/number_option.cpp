#include "cli/number_option.hpp"

#include <charconv>
#include <cmath>

#include <fmt/format.h>

#include "core/text.hpp"

namespace baustelle::cli {

namespace {

/// text without one leading '+' (from_chars takes none).
std::string_view unsignedPart(std::string_view text) {
  if (!text.empty() && text[0] == '+') text.remove_prefix(1);
  return text;
}

/// The whole of text parsed by from_chars, or the error.
template <typename T>
std::errc parseAll(std::string_view text, T& out) {
  if (text.empty()) return std::errc::invalid_argument;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  if (ec != std::errc()) return ec;
  return end == text.data() + text.size() ? std::errc() : std::errc::invalid_argument;
}

std::string notInRange(std::string_view text, const std::string& range) {
  return fmt::format("{} is not in {}", abbreviated(text), range);
}

}  // namespace

bool Interval::contains(double v) const {
  return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
}

std::string Interval::text() const {
  const double big = std::numeric_limits<double>::max();
  if (lo == -big && hi == big) return "finite";
  return fmt::format("{}{:g}, {:g}{}", lo_open ? '(' : '[', lo, hi, hi_open ? ')' : ']');
}

std::optional<double> parseNumber(std::string_view text, const Interval& range,
                                  std::string& problem) {
  double v = 0;
  const std::string_view digits = unsignedPart(text);
  // from_chars also reads "nan", "inf" and "infinity": not finite numbers for an option.
  const bool word = digits.find_first_of("nNiI") != std::string_view::npos;
  const std::errc ec = word ? std::errc::invalid_argument : parseAll(digits, v);
  if (ec != std::errc() || !std::isfinite(v)) {
    problem = fmt::format("'{}' is not a finite number", abbreviated(text));
    return std::nullopt;
  }
  if (!range.contains(v)) {
    problem = notInRange(text, range.text());
    return std::nullopt;
  }
  return v;
}

std::optional<long long> parseSigned(std::string_view text, long long lo, long long hi,
                                     std::string& problem) {
  long long v = 0;
  const std::errc ec = parseAll(text.starts_with("+") ? text.substr(1) : text, v);
  const std::string range = fmt::format("[{}, {}]", lo, hi);
  if (ec == std::errc::result_out_of_range || (ec == std::errc() && (v < lo || v > hi))) {
    problem = notInRange(text, range);
    return std::nullopt;
  }
  if (ec != std::errc()) {
    problem = fmt::format("'{}' is not a whole number", abbreviated(text));
    return std::nullopt;
  }
  return v;
}

std::optional<std::uint64_t> parseUnsigned(std::string_view text, std::uint64_t lo,
                                           std::uint64_t hi, std::string& problem) {
  std::uint64_t v = 0;
  const std::errc ec = parseAll(unsignedPart(text), v);
  const std::string range = fmt::format("[{}, {}]", lo, hi);
  // "-1" is a whole number, just not one of these (unsigned from_chars reads no sign).
  long long negative = 0;
  const bool is_negative =
      text.starts_with("-") && parseAll(text, negative) != std::errc::invalid_argument;
  if (ec == std::errc::result_out_of_range || is_negative ||
      (ec == std::errc() && (v < lo || v > hi))) {
    problem = notInRange(text, range);
    return std::nullopt;
  }
  if (ec != std::errc()) {
    problem = fmt::format("'{}' is not a whole number", abbreviated(text));
    return std::nullopt;
  }
  return v;
}

CLI::Option* addNumber(CLI::App* cmd, const std::string& name, double& value,
                       const std::string& help, const Interval& range) {
  auto* option = cmd->add_option_function<std::string>(
      name,
      [&value, name, range](const std::string& text) {
        std::string problem;
        const auto v = parseNumber(text, range, problem);
        if (!v) throw CLI::ValidationError(name, problem);
        value = *v;
      },
      help);
  option->type_name(range.text() == "finite" ? "NUMBER" : "NUMBER in " + range.text());
  option->default_str(fmt::format("{}", value));
  return option;
}

CLI::Option* addNumberPair(CLI::App* cmd, const std::string& name, std::array<double, 2>& value,
                           const std::string& help, const Interval& first, const Interval& second) {
  auto* option = cmd->add_option_function<std::vector<std::string>>(
      name,
      [&value, name, first, second](const std::vector<std::string>& texts) {
        if (texts.size() != 2)
          throw CLI::ValidationError(name, fmt::format("takes 2 numbers, got {}", texts.size()));
        std::array<double, 2> parsed{};
        for (int k = 0; k < 2; ++k) {
          std::string problem;
          const auto v = parseNumber(texts[k], k == 0 ? first : second, problem);
          if (!v) throw CLI::ValidationError(name, problem);
          parsed[k] = *v;
        }
        value = parsed;
      },
      help);
  option->expected(2);
  option->type_name(fmt::format("NUMBER in {} and {}", first.text(), second.text()));
  option->default_str(fmt::format("{} {}", value[0], value[1]));
  return option;
}

}  // namespace baustelle::cli
