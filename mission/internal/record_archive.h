// The archives of the typed records (herd/mission/records.h, docs/batch.md "Typed records"): a record's keys are
// listed once, in a visit(Archive&, Record&) naming each key and its rule; a RecordWriter writes the JSON, a
// RecordReader reads and checks it (InputError naming file, key and rule). Keys that a record does not know are
// left alone by the reader (lines of other tools), and never written.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "herd/core/error.h"

namespace herd::mission::records {
using nlohmann::json;

//! How a key is read and written. Plain members: kRequired (must be there) or kDefaulted (absent or null keeps
//! the member's default; always written). std::optional members: kOmitted (nullopt = no key) or kNull (nullopt =
//! null, the key always written).
enum class Rule { kRequired, kDefaulted, kOmitted, kNull };

// Declares the visit of record T: template <class A, class S> void visit(A& a, S& s) for S = T or const T.
#define HERD_RECORD_FIELDS(T) \
  template <class A, class S, std::enable_if_t<std::is_same_v<std::remove_const_t<S>, T>, int> = 0> \
  void visit(A& a, S& s)

class RecordWriter {
 public:
  json out = json::object();

  template <class T>
  void field(const char* k, const T& v, Rule = Rule::kRequired) { out[k] = v; }
  template <class T>
  void field(const char* k, const std::optional<T>& v, Rule r = Rule::kOmitted) {
    if (v) out[k] = *v;
    else if (r == Rule::kNull) out[k] = nullptr;
  }
  template <class T>
  void object(const char* k, const T& v) {
    RecordWriter w;
    visit(w, v);
    out[k] = std::move(w.out);
  }
  template <class T>
  void object(const char* k, const std::optional<T>& v) {
    if (v) object(k, *v);
  }
};

class RecordReader {
 public:
  //! `where` names the file (and line) in errors; `path` prefixes the keys ("collisions.").
  RecordReader(const json& j, std::string where, std::string path = "")
      : j_(j), where_(std::move(where)), path_(std::move(path)) {
    if (!j_.is_object()) throw InputError(where_, path_.empty() ? "" : path_.substr(0, path_.size() - 1),
                                          "must be a JSON object");
  }

  template <class T>
  void field(const char* k, T& v, Rule r = Rule::kRequired) {
    if (const json* x = find(k, r == Rule::kRequired)) decode(*x, &v, path_ + k);
  }
  template <class T>
  void field(const char* k, std::optional<T>& v, Rule = Rule::kOmitted) {
    v.reset();
    if (const json* x = find(k, false)) decode(*x, &v.emplace(), path_ + k);
  }
  template <class T>
  void object(const char* k, T& v) {
    if (const json* x = find(k, true)) read_object(*x, k, &v);
  }
  template <class T>
  void object(const char* k, std::optional<T>& v) {
    v.reset();
    if (const json* x = find(k, false)) read_object(*x, k, &v.emplace());
  }

 private:
  // The value of key k; nullptr when absent or null (InputError when `required`).
  const json* find(const char* k, bool required) const {
    const auto it = j_.find(k);
    if (it != j_.end() && !it->is_null()) return &*it;
    if (required) throw InputError(where_, path_ + k, "is required");
    return nullptr;
  }
  template <class T>
  void read_object(const json& x, const char* k, T* v) const {
    RecordReader r(x, where_, path_ + k + ".");
    visit(r, *v);
  }
  [[noreturn]] void fail(const std::string& key, const char* rule) const { throw InputError(where_, key, rule); }

  void decode(const json& x, std::string* v, const std::string& key) const {
    if (!x.is_string()) fail(key, "must be a string");
    *v = x.get<std::string>();
  }
  void decode(const json& x, bool* v, const std::string& key) const {
    if (!x.is_boolean()) fail(key, "must be true or false");
    *v = x.get<bool>();
  }
  void decode(const json& x, double* v, const std::string& key) const {
    if (!x.is_number()) fail(key, "must be a number or null");
    *v = x.get<double>();
  }
  // A count: an integer >= 0 (signed when it came from Python, unsigned when parsed from text).
  static bool is_count(const json& x) {
    return x.is_number_unsigned() || (x.is_number_integer() && x.get<long long>() >= 0);
  }
  void decode(const json& x, std::uint64_t* v, const std::string& key) const {
    if (!is_count(x)) fail(key, "must be a non-negative integer");
    *v = x.get<std::uint64_t>();
  }
  void decode(const json& x, json* v, const std::string& key) const {
    if (!x.is_object()) fail(key, "must be an object");
    *v = x;
  }
  void decode(const json& x, std::vector<double>* v, const std::string& key) const {
    if (!x.is_array()) fail(key, "must be an array of numbers");
    v->clear();
    for (const json& e : x) {
      if (!e.is_number() && !e.is_null()) fail(key, "must be an array of numbers");
      v->push_back(e.is_null() ? std::numeric_limits<double>::quiet_NaN() : e.get<double>());
    }
  }
  void decode(const json& x, std::vector<std::string>* v, const std::string& key) const {
    if (!x.is_array()) fail(key, "must be an array of strings");
    v->clear();
    for (const json& e : x) {
      if (!e.is_string()) fail(key, "must be an array of strings");
      v->push_back(e.get<std::string>());
    }
  }
  void decode(const json& x, std::map<std::string, std::uint64_t>* v, const std::string& key) const {
    if (!x.is_object()) fail(key, "must be an object of counts");
    v->clear();
    for (auto it = x.begin(); it != x.end(); ++it) {
      if (!is_count(*it)) fail(key + "." + it.key(), "must be a non-negative integer");
      (*v)[it.key()] = it->get<std::uint64_t>();
    }
  }

  const json& j_;
  std::string where_, path_;
};

}  // namespace herd::mission::records
