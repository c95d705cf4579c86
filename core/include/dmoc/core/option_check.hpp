// Range checks of an options struct's fields, for its validate(): the first field out of
// range becomes the message, naming the struct, the field, its value and what is allowed
// (as OSQP's settings checks and Ceres' Solver::Options::IsValid do). NaN is never in range.
#pragma once

#include <cstdio>
#include <limits>
#include <string>

namespace dmoc {

class OptionCheck {
 public:
  static constexpr double largest = std::numeric_limits<double>::max();
  static constexpr double infinity = std::numeric_limits<double>::infinity();

  explicit OptionCheck(const char* owner) : owner_(owner) {}

  /// min <= value <= max (max = infinity admits an infinite value; the default does not).
  OptionCheck& range(const char* field, double value, double min, double max = largest) {
    if (message_.empty() && !(value >= min && value <= max)) fail(field, value, min, max, "");
    return *this;
  }
  /// min < value <= max.
  OptionCheck& above(const char* field, double value, double min, double max = largest) {
    if (message_.empty() && !(value > min && value <= max)) fail(field, value, min, max, "above ");
    return *this;
  }
  /// A condition between fields, with the message to give when it fails.
  OptionCheck& require(bool condition, const char* what) {
    if (message_.empty() && !condition) message_ = std::string(owner_) + ": " + what;
    return *this;
  }
  /// A nested struct's own validate() message, prefixed with this struct's field.
  OptionCheck& nested(const char* field, const std::string& message) {
    if (message_.empty() && !message.empty())
      message_ = std::string(owner_) + "." + field + " -> " + message;
    return *this;
  }
  /// Empty when every field checked is in range.
  const std::string& message() const { return message_; }

 private:
  void fail(const char* field, double value, double min, double max, const char* strict) {
    const bool above = strict[0] != '\0';
    char text[256];
    if (max == infinity) {
      std::snprintf(text, sizeof text, "%s.%s is %g; it must be %s %g", owner_, field, value,
                    above ? "above" : "at least", min);
    } else if (max >= largest) {
      std::snprintf(text, sizeof text, "%s.%s is %g; it must be finite and %s %g", owner_, field,
                    value, above ? "above" : "at least", min);
    } else {
      std::snprintf(text, sizeof text, "%s.%s is %g; it must be %s %g and at most %g", owner_,
                    field, value, above ? "above" : "at least", min, max);
    }
    message_ = text;
  }

  const char* owner_;
  std::string message_;
};

}  // namespace dmoc
