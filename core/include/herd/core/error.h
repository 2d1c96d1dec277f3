// The one error type of herd: every failure a user can cause or meet carries the file, the key and the rule as
// fields, and a kind that decides the exit code (docs/cli.md). Expected mission outcomes are values, not errors.
#pragma once

#include <stdexcept>
#include <string>

namespace herd {

//! Base of every error herd throws on purpose. what() is "FILE: key 'KEY': RULE" (parts that are empty left out).
class Error : public std::runtime_error {
 public:
  //! What went wrong, and so the exit code of the command line.
  enum class Kind {
    kInput,        //!< bad input or usage: unreadable/corrupt file, invalid value (exit 2)
    kEnvironment,  //!< the environment failed: an output could not be written, out of memory (exit 3)
    kInternal,     //!< a broken internal invariant: a bug in herd (exit 4)
  };

  //! A structured error: `file` (the file, or the source such as "herd render" for an option; may be empty),
  //! `key` (dotted scenario key or option; may be empty), `rule` (never empty).
  Error(Kind kind, std::string file, std::string key, std::string rule)
      : std::runtime_error(compose(file, key, rule)),
        kind_(kind), file_(std::move(file)), key_(std::move(key)), rule_(std::move(rule)) {}

  Kind kind() const noexcept { return kind_; }
  const std::string& file() const noexcept { return file_; }  //!< the file or source concerned, "" if none
  const std::string& key() const noexcept { return key_; }    //!< the key or option concerned, "" if none
  const std::string& rule() const noexcept { return rule_; }  //!< the rule broken, or the OS error

  //! The same error with `context` appended to the rule (e.g. " (with --sweep values {...})").
  Error with_context(const std::string& context) const { return Error(kind_, file_, key_, rule_ + context); }
  //! The same error naming `file` when it named none.
  Error in_file(const std::string& file) const { return Error(kind_, file_.empty() ? file : file_, key_, rule_); }

  static std::string compose(const std::string& file, const std::string& key, const std::string& rule) {
    std::string s = file;
    if (!key.empty()) s += (s.empty() ? "key '" : ": key '") + key + "'";
    if (!rule.empty()) s += (s.empty() ? "" : ": ") + rule;
    return s;
  }

 private:
  Kind kind_;
  std::string file_, key_, rule_;
};

//! Bad input or usage (exit code 2).
class InputError : public Error {
 public:
  InputError(std::string file, std::string key, std::string rule)
      : Error(Kind::kInput, std::move(file), std::move(key), std::move(rule)) {}
  InputError(const Error& e) : Error(e) {}  // NOLINT: re-throw a structured error as input error
};

//! An output or the machine failed: disk full, permission, device error (exit code 3). `rule` holds the OS error.
class EnvironmentError : public Error {
 public:
  EnvironmentError(std::string file, std::string os_error)
      : Error(Kind::kEnvironment, std::move(file), "", std::move(os_error)) {}
};

//! A broken internal invariant (exit code 4): `file` is "SOURCE:LINE" of the check, `key` the condition's text.
class InternalError : public Error {
 public:
  InternalError(std::string where, std::string condition, std::string rule)
      : Error(Kind::kInternal, std::move(where), std::move(condition), std::move(rule)) {}
};

namespace detail {
//! Throws InternalError for HERD_DEMAND: `file` is cut to its last two components (e.g. "planning/planner.cc").
[[noreturn]] inline void demand_failed(const char* file, int line, const char* condition) {
  std::string f(file);
  const auto last = f.find_last_of('/');
  const auto prev = last == std::string::npos || last == 0 ? std::string::npos : f.find_last_of('/', last - 1);
  if (prev != std::string::npos) f = f.substr(prev + 1);
  throw InternalError(f + ":" + std::to_string(line), condition, "internal invariant broken (a bug; please report it)");
}
}  // namespace detail

}  // namespace herd

//! Checks an internal invariant (never user input: that is an InputError): throws herd::InternalError naming the
//! source file:line and the condition when it is false. Always on, in every build type.
#define HERD_DEMAND(condition)                                                  \
  do {                                                                          \
    if (!(condition)) ::herd::detail::demand_failed(__FILE__, __LINE__, #condition); \
  } while (0)
