// The scenario schema's archives (docs/scenario.md, "The schema"): a section's keys are listed once, in a template
// visit(Archive&, ...) naming each key, its unit, rule and echo, and its cross-key rules as named checks; a Reader
// parses and validates it (running the checks), a Writer echoes it, a Describer lists its descriptors
// (scenario_keys()).
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "herd/core/error.h"
#include "herd/control/params.h"
#include "herd/mission/scenario.h"

namespace herd::mission::schema {
using control::Vec3;
using nlohmann::json;

inline std::string brief(const json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

// A JSON object read strictly: typed getters with defaults, and every key not read is an error.
class Obj {
 public:
  Obj(const json& j, std::string path, const std::string& file) : j_(j), path_(std::move(path)), file_(file) {
    if (!j_.is_object()) fail(path_.empty() ? "the scenario" : path_, "must be a JSON object", j_);
  }

  [[noreturn]] void fail(const std::string& key, const std::string& rule, const json& got) const {
    throw InputError(file_, key, rule + ", got " + brief(got));
  }
  [[noreturn]] void fail_msg(const std::string& key, const std::string& msg) const {
    throw InputError(file_, key, msg);
  }
  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  bool has(const std::string& k) const { return j_.contains(k) && !j_.at(k).is_null(); }
  void skip(const std::string& k) { used_.insert(k); }  // read as absent
  const json& raw(const std::string& k) {
    used_.insert(k);
    return j_.at(k);
  }
  double number(const std::string& k, double def) { return has(k) ? number(k) : (used_.insert(k), def); }
  double number(const std::string& k) {
    if (!j_.contains(k)) fail_msg(key(k), "is required");
    const json& v = raw(k);
    if (!v.is_number()) fail(key(k), "must be a number", v);
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(key(k), "must be finite", v);
    return d;
  }
  double positive(const std::string& k, double def) {
    const double d = number(k, def);
    if (!(d > 0.0)) fail(key(k), "must be > 0", json(d));
    return d;
  }
  double non_negative(const std::string& k, double def) {
    const double d = number(k, def);
    if (!(d >= 0.0)) fail(key(k), "must be >= 0", json(d));
    return d;
  }
  long long integer(const std::string& k, long long def, long long lo, long long hi) {
    return has(k) ? integer(k, lo, hi) : (used_.insert(k), def);
  }
  long long integer(const std::string& k, long long lo, long long hi) {
    if (!j_.contains(k)) fail_msg(key(k), "is required");
    const json& v = raw(k);
    if (!v.is_number_integer() && !(v.is_number_float() && std::floor(v.get<double>()) == v.get<double>()))
      fail(key(k), "must be an integer", v);
    const double d = v.get<double>();
    if (d < static_cast<double>(lo) || d > static_cast<double>(hi))
      fail(key(k), "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", v);
    return static_cast<long long>(d);
  }
  bool boolean(const std::string& k, bool def) {
    if (!has(k)) return used_.insert(k), def;
    const json& v = raw(k);
    if (!v.is_boolean()) fail(key(k), "must be true or false", v);
    return v.get<bool>();
  }
  std::string string(const std::string& k, const std::string& def, const std::vector<std::string>& allowed = {}) {
    if (!has(k)) return used_.insert(k), def;
    const json& v = raw(k);
    if (!v.is_string()) fail(key(k), "must be a string", v);
    const std::string s = v.get<std::string>();
    bool ok = allowed.empty();
    std::string list;
    for (const auto& a : allowed) {
      ok = ok || a == s;
      list += (list.empty() ? "" : ", ") + a;
    }
    if (!ok) fail(key(k), "must be one of " + list, v);
    return s;
  }
  Vec3 point_value(const json& v, const std::string& k, int dim) const {
    if (!v.is_array() || static_cast<int>(v.size()) != dim)
      fail(k, "must be an array of " + std::to_string(dim) + " numbers (dimension " + std::to_string(dim) + ")", v);
    Vec3 p = Vec3::Zero();
    for (int c = 0; c < dim; ++c) {
      if (!v[c].is_number() || !std::isfinite(v[c].get<double>())) fail(k, "must hold finite numbers", v);
      p[c] = v[c].get<double>();
    }
    return p;
  }
  Vec3 point(const std::string& k, int dim) {
    if (!j_.contains(k)) fail_msg(key(k), "is required");
    return point_value(raw(k), key(k), dim);
  }
  std::vector<Vec3> points(const std::string& k, int dim, std::size_t min_count, long long max_count) {
    const json& v = raw(k);
    if (!v.is_array()) fail(key(k), "must be an array of positions", v);
    if (v.size() < min_count) fail(key(k), "must hold at least " + std::to_string(min_count) + " positions", v);
    if (v.size() > static_cast<std::size_t>(max_count))
      fail_msg(key(k), "must hold at most " + std::to_string(max_count) + " positions, got " + std::to_string(v.size()));
    std::vector<Vec3> out;
    for (std::size_t i = 0; i < v.size(); ++i) out.push_back(point_value(v[i], key(k) + "[" + std::to_string(i) + "]", dim));
    return out;
  }
  Obj object(const std::string& k) {
    if (!j_.contains(k)) fail_msg(key(k), "is required");
    return Obj(raw(k), key(k), file_);
  }
  std::optional<Obj> optional_object(const std::string& k) {
    if (!has(k)) return used_.insert(k), std::nullopt;
    return Obj(raw(k), key(k), file_);
  }
  void done() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key())) fail_msg(key(it.key()), "unknown key (misspelt? see docs/scenario.md)");
  }
  const std::string& file() const { return file_; }

 private:
  const json& j_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> used_;
};

// When a key is echoed. The one rule: a kChanged key or section (added after herd.result/1, so older results stay
// byte-identical) is left out when it equals its default; kAlways is always written, kNever never.
enum class Echo { kAlways, kChanged, kNever };

// A key's unit, rule and echo; built as positive("m").changed() etc.
struct Spec {
  enum Bound { kAny, kPositive, kNonNegative };
  const char* unit = "";
  Bound bound = kAny;
  Echo echo = Echo::kAlways;
  bool required = false;
  double max = std::numeric_limits<double>::infinity();  // values above it fail with max_rule
  bool strict = false;                                   // values equal to max fail too
  const char* max_rule = "";
  const char* shown = "";  // the default as docs/scenario.md writes it, when a sentinel ("auto", "derived")
  int size = 0;            // numbers of a position; 0 = the scenario's dimension

  Spec changed() const { return with([](Spec& s) { s.echo = Echo::kChanged; }); }
  Spec never() const { return with([](Spec& s) { s.echo = Echo::kNever; }); }
  Spec echo_if(bool on) const { return on ? *this : never(); }
  Spec needed() const { return with([](Spec& s) { s.required = true; }); }
  Spec shown_as(const char* t) const { return with([t](Spec& s) { s.shown = t; }); }
  Spec sized(int n) const { return with([n](Spec& s) { s.size = n; }); }
  Spec at_most(double m, const char* rule) const { return with([=](Spec& s) { s.max = m, s.max_rule = rule; }); }
  Spec below(double m, const char* rule) const {
    return with([=](Spec& s) { s.max = m, s.strict = true, s.max_rule = rule; });
  }

 private:
  template <class F> Spec with(F f) const {
    Spec s = *this;
    f(s);
    return s;
  }
};
inline Spec any(const char* unit = "") { return Spec{unit}; }
inline Spec positive(const char* unit = "") { return Spec{unit, Spec::kPositive}; }
inline Spec non_negative(const char* unit = "") { return Spec{unit, Spec::kNonNegative}; }

// The names of an enumerated key, in the order its error message lists them.
template <class E> using Choices = std::vector<std::pair<const char*, E>>;

template <class E> const char* name_of(const Choices<E>& c, E v) {
  for (const auto& [n, e] : c)
    if (e == v) return n;
  return c.front().first;
}

//! Parses a section: absent or null keys keep the member's value (its default); given ones are checked.
//! Optional members (std::optional) stay empty when absent; a list's items and a section's named checks are read
//! in place. `dim` is read when a position is (the dimension key sets it first).
class Reader {
 public:
  static constexpr bool kReading = true;
  Reader(Obj& o, const int& dim) : o_(o), dim_(&dim) {}
  Reader(Obj& o, const int&& dim) = delete;

  bool given(const char* k) const { return o_.has(k); }
  [[noreturn]] void fail(const std::string& k, const std::string& msg) const { o_.fail_msg(o_.key(k), msg); }
  //! A named cross-key check: runs when the Reader reaches it (after the keys above it), never for the echo.
  template <class F> void check(const char*, F&& rule) { rule(*this); }

  void number(const char* k, double& v, const Spec& s) {
    if (!s.required && !o_.has(k)) return o_.skip(k);
    const double d = o_.number(k);
    if (s.bound == Spec::kPositive && !(d > 0.0)) o_.fail(o_.key(k), "must be > 0", json(d));
    if (s.bound == Spec::kNonNegative && !(d >= 0.0)) o_.fail(o_.key(k), "must be >= 0", json(d));
    if (d > s.max || (s.strict && d == s.max)) o_.fail(o_.key(k), s.max_rule, json(d));
    v = d;
  }
  template <class T> void integer(const char* k, T& v, long long lo, long long hi, const Spec& s) {
    if (!s.required && !o_.has(k)) return o_.skip(k);
    v = static_cast<T>(o_.integer(k, lo, hi));
  }
  void boolean(const char* k, bool& v, const Spec&) { v = o_.boolean(k, v); }
  void text(const char* k, std::string& v, const std::vector<std::string>& allowed, const Spec&) {
    v = o_.string(k, v, allowed);
  }
  template <class E> void choice(const char* k, E& v, const Choices<E>& c, const Spec&) {
    std::vector<std::string> names;
    for (const auto& p : c) names.emplace_back(p.first);
    const std::string s = o_.string(k, name_of(c, v), names);
    for (const auto& [n, e] : c)
      if (s == n) v = e;
  }
  void point(const char* k, Vec3& v, const Spec& s) { v = o_.point(k, s.size ? s.size : *dim_); }
  template <class T> void number(const char* k, std::optional<T>& v, const Spec& s) {
    if (!o_.has(k)) return o_.skip(k);
    double d = 0.0;
    number(k, d, s);
    v = d;
  }
  template <class T> void integer(const char* k, std::optional<T>& v, long long lo, long long hi, const Spec&) {
    if (!o_.has(k)) return o_.skip(k);
    v = static_cast<T>(o_.integer(k, lo, hi));
  }
  void text(const char* k, std::optional<std::string>& v, const std::vector<std::string>& allowed, const Spec&) {
    if (!o_.has(k)) return o_.skip(k);
    v = o_.string(k, "", allowed);
  }
  void point(const char* k, std::optional<Vec3>& v, const Spec& s) {
    if (!o_.has(k)) return o_.skip(k);
    v = o_.point(k, s.size ? s.size : *dim_);
  }
  //! A list of positions, [min_count, max_count] of them.
  void points(const char* k, std::optional<std::vector<Vec3>>& v, std::size_t min_count, long long max_count,
              const Spec&) {
    if (!o_.has(k)) return o_.skip(k);
    v = o_.points(k, *dim_, min_count, max_count);
  }
  //! A path [[t, x, y(, z)], ...] of at most max_count points with strictly increasing finite times [s].
  void path(const char* k, std::vector<double>& t, std::vector<Vec3>& p, long long max_count, const Spec& s) {
    if (!s.required && !o_.has(k)) return o_.skip(k);
    if (!o_.has(k)) o_.fail_msg(o_.key(k), "is required");
    const int dim = *dim_;
    const std::string key = o_.key(k), shape = "[t, x, y" + std::string(dim == 3 ? ", z" : "") + "]";
    const json& v = o_.raw(k);
    if (!v.is_array() || v.empty()) o_.fail(key, "must be a non-empty array of " + shape + " points", v);
    if (v.size() > static_cast<std::size_t>(max_count))
      o_.fail_msg(key, "must hold at most " + std::to_string(max_count) + " points, got " + std::to_string(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string ki = key + "[" + std::to_string(i) + "]";
      const json& e = v[i];
      if (!e.is_array() || static_cast<int>(e.size()) != dim + 1)
        o_.fail(ki, "must be " + shape + " (" + std::to_string(dim + 1) + " numbers, dimension " + std::to_string(dim) + ")", e);
      for (const json& x : e)
        if (!x.is_number() || !std::isfinite(x.get<double>())) o_.fail(ki, "must hold finite numbers", e);
      const double time = e[0].get<double>();
      if (!t.empty() && !(time > t.back())) o_.fail(ki, "times must be strictly increasing along the path", e);
      Vec3 q = Vec3::Zero();
      for (int c = 0; c < dim; ++c) q[c] = e[c + 1].get<double>();
      t.push_back(time);
      p.push_back(q);
    }
  }
  template <class F> void section(const char* k, const Spec& s, F&& visit) {
    std::optional<Obj> sub = s.required ? std::optional<Obj>(o_.object(k)) : o_.optional_object(k);
    if (!sub) return;
    Reader r(*sub, *dim_);
    visit(r);
    sub->done();
  }
  //! A section whose presence matters: v is set when it is given.
  template <class T, class F> void optional_section(const char* k, std::optional<T>& v, const Spec& s, F&& visit) {
    section(k, s, [&](Reader& r) { visit(r, v.emplace()); });
  }
  //! A list of at most max_count objects (`what` names them in its rule, `noun` in its count).
  template <class T, class F>
  void list(const char* k, std::vector<T>& v, long long max_count, const char* what, const char* noun, const Spec&,
            F&& visit) {
    if (!o_.has(k)) return o_.skip(k);
    const json& a = o_.raw(k);
    if (!a.is_array()) o_.fail(o_.key(k), std::string("must be an array of ") + what, a);
    if (a.size() > static_cast<std::size_t>(max_count))
      o_.fail_msg(o_.key(k), "must hold at most " + std::to_string(max_count) + " " + noun);
    for (std::size_t i = 0; i < a.size(); ++i) {
      Obj item(a[i], o_.key(k) + "[" + std::to_string(i) + "]", o_.file());
      Reader r(item, *dim_);
      visit(r, v.emplace_back());
      item.done();
    }
  }

 private:
  Obj& o_;
  const int* dim_;
};

//! Echoes a section into a JSON object; `defaults` (the same section of a default scenario, null = write every key)
//! decides what kChanged leaves out.
class Writer {
 public:
  static constexpr bool kReading = false;
  Writer(json* out, const json* defaults, int dim) : out_(out), def_(defaults), dim_(dim) {}

  void number(const char* k, const double& v, const Spec& s) { put(k, json(v), s.echo); }
  template <class T> void integer(const char* k, const T& v, long long, long long, const Spec& s) { put(k, json(v), s.echo); }
  void boolean(const char* k, const bool& v, const Spec& s) { put(k, json(v), s.echo); }
  void text(const char* k, const std::string& v, const std::vector<std::string>&, const Spec& s) { put(k, json(v), s.echo); }
  template <class E> void choice(const char* k, const E& v, const Choices<E>& c, const Spec& s) {
    put(k, json(name_of(c, v)), s.echo);
  }
  void point(const char* k, const Vec3& v, const Spec& s) { put(k, position(v, s.size ? s.size : dim_), s.echo); }
  // An optional member is written when it holds a value (and its echo says so).
  template <class T> void number(const char* k, const std::optional<T>& v, const Spec& s) {
    if (v) put(k, json(*v), s.echo);
  }
  template <class T> void integer(const char* k, const std::optional<T>& v, long long, long long, const Spec& s) {
    if (v) put(k, json(*v), s.echo);
  }
  void text(const char* k, const std::optional<std::string>& v, const std::vector<std::string>&, const Spec& s) {
    if (v) put(k, json(*v), s.echo);
  }
  void point(const char* k, const std::optional<Vec3>& v, const Spec& s) {
    if (v) point(k, *v, s);
  }
  void points(const char* k, const std::optional<std::vector<Vec3>>& v, std::size_t, long long, const Spec& s) {
    if (!v) return;
    json a = json::array();
    for (const Vec3& p : *v) a.push_back(position(p, dim_));
    put(k, std::move(a), s.echo);
  }
  void path(const char* k, const std::vector<double>& t, const std::vector<Vec3>& p, long long, const Spec& s) {
    json a = json::array();
    for (std::size_t i = 0; i < t.size(); ++i) {
      json e = json::array({t[i]});
      for (int c = 0; c < dim_; ++c) e.push_back(p[i][c]);
      a.push_back(std::move(e));
    }
    put(k, std::move(a), s.echo);
  }
  template <class F> void check(const char*, F&&) {}
  template <class F> void section(const char* k, const Spec& s, F&& visit) {
    if (s.echo == Echo::kNever) return;
    json sub = json::object();
    const json* d = def_ && def_->contains(k) ? &def_->at(k) : nullptr;
    Writer w(&sub, d, dim_);
    visit(w);
    put(k, std::move(sub), s.echo);
  }
  template <class T, class F> void optional_section(const char* k, std::optional<T>& v, const Spec& s, F&& visit) {
    if (v) section(k, s, [&](Writer& w) { visit(w, *v); });
  }
  // Each item's kChanged keys are compared with a default item's.
  template <class T, class F>
  void list(const char* k, std::vector<T>& v, long long, const char*, const char*, const Spec& s, F&& visit) {
    T def_item{};
    json d = json::object();
    Writer dw(&d, nullptr, dim_);
    visit(dw, def_item);
    json a = json::array();
    for (T& item : v) {
      json e = json::object();
      Writer w(&e, &d, dim_);
      visit(w, item);
      a.push_back(std::move(e));
    }
    put(k, std::move(a), s.echo);
  }

 private:
  static json position(const Vec3& v, int n) {
    json a = json::array();
    for (int c = 0; c < n; ++c) a.push_back(v[c]);
    return a;
  }
  void put(const char* k, json v, Echo e) {
    if (e == Echo::kNever) return;
    if (e == Echo::kChanged && def_ && def_->contains(k) && def_->at(k) == v) return;
    (*out_)[k] = std::move(v);
  }
  json* out_;
  const json* def_;
  int dim_;
};

//! Lists each key with its type, default (the member's value in a default scenario), unit and choices.
class Describer {
 public:
  static constexpr bool kReading = false;
  Describer(std::vector<KeyInfo>* out, std::string prefix) : out_(out), prefix_(std::move(prefix)) {}

  void number(const char* k, const double& v, const Spec& s) { add(k, "number", json(v), s); }
  template <class T> void integer(const char* k, const T& v, long long, long long, const Spec& s) {
    add(k, "integer", json(v), s);
  }
  void boolean(const char* k, const bool& v, const Spec& s) { add(k, "boolean", json(v), s); }
  void text(const char* k, const std::string& v, const std::vector<std::string>& allowed, const Spec& s) {
    add(k, "string", json(v), s).choices = allowed;
  }
  template <class E> void choice(const char* k, const E& v, const Choices<E>& c, const Spec& s) {
    KeyInfo& info = add(k, "string", json(name_of(c, v)), s);
    for (const auto& p : c) info.choices.emplace_back(p.first);
  }
  void point(const char* k, const Vec3&, const Spec& s) { add(k, "position", json(), s); }
  template <class T> void number(const char* k, const std::optional<T>&, const Spec& s) { add(k, "number", json(), s); }
  template <class T> void integer(const char* k, const std::optional<T>&, long long, long long, const Spec& s) {
    add(k, "integer", json(), s);
  }
  void text(const char* k, const std::optional<std::string>&, const std::vector<std::string>& allowed, const Spec& s) {
    add(k, "string", json(), s).choices = allowed;
  }
  void point(const char* k, const std::optional<Vec3>&, const Spec& s) { add(k, "position", json(), s); }
  void points(const char* k, const std::optional<std::vector<Vec3>>&, std::size_t, long long, const Spec& s) {
    add(k, "positions", json(), s);
  }
  void path(const char* k, const std::vector<double>&, const std::vector<Vec3>&, long long, const Spec& s) {
    add(k, "path", json(), s);
  }
  template <class F> void check(const char*, F&&) {}
  template <class F> void section(const char* k, const Spec&, F&& visit) {
    Describer d(out_, prefix_ + k + ".");
    visit(d);
  }
  template <class T, class F> void optional_section(const char* k, std::optional<T>&, const Spec&, F&& visit) {
    T def{};
    Describer d(out_, prefix_ + k + ".");
    visit(d, def);
  }
  // The list's row, then its items' keys as `list[].key`.
  template <class T, class F>
  void list(const char* k, std::vector<T>&, long long, const char*, const char*, const Spec& s, F&& visit) {
    add(k, "list", json::array(), s);
    T def{};
    Describer d(out_, prefix_ + k + "[].");
    visit(d, def);
  }

 private:
  KeyInfo& add(const char* k, const char* type, json def, const Spec& s) {
    out_->push_back({prefix_ + k, type, s.required ? json() : std::move(def), s.shown, s.unit, {}, s.required});
    return out_->back();
  }
  std::vector<KeyInfo>* out_;
  std::string prefix_;
};

}  // namespace herd::mission::schema
