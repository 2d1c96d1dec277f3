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
  };

  //! A structured error: `file` (may be empty), `key` (dotted scenario key or option; may be empty), `rule`.
  Error(Kind kind, std::string file, std::string key, std::string rule)
      : std::runtime_error(compose(file, key, rule)),
        kind_(kind), file_(std::move(file)), key_(std::move(key)), rule_(std::move(rule)) {}
  //! An input error whose whole text is `message` (file and key already spelt out in it).
  explicit Error(const std::string& message) : Error(Kind::kInput, "", "", message) {}

  Kind kind() const noexcept { return kind_; }
  const std::string& file() const noexcept { return file_; }  //!< the file concerned, "" if none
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
  using Error::Error;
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

}  // namespace herd
