#pragma once
// A named choice (issue 23): the one list a config key's allowed values, its InputError, the CLI's
// listings and the docs are read from, in the spirit of mav_active_3d_planning's
// ModuleFactoryRegistry (a name per strategy, written once beside its class).
//
// Unlike theirs, entries are not added by self-registering statics: this project's modules are
// static libraries, and a linker drops an object file nothing references, so a strategy that only
// registers itself would silently vanish from the list. Each module instead builds its registry in
// one function of the .cpp that defines the strategies (a function-local static, built on first
// use, so no static-initialisation order matters either), and the classes' names come from that
// table.

#include <string>
#include <utility>
#include <vector>

#include "nbv/core/error.hpp"

namespace nbv {

/// Entries of one choice, in the order they are listed. `Entry` has a `std::string name` and a
/// `std::string description` (one line, for listings and docs), plus whatever the choice needs
/// (a factory, flags).
template <typename Entry>
class Registry {
 public:
  /// @param key the config key the names are values of ("evaluation.type"), named by errors.
  /// @param what what one entry is, for errors ("evaluator").
  Registry(std::string key, std::string what, std::vector<Entry> entries)
      : key_(std::move(key)), what_(std::move(what)), entries_(std::move(entries)) {}

  /// @return the entry named `name`, nullptr when there is none.
  const Entry* find(const std::string& name) const {
    for (const Entry& e : entries_)
      if (e.name == name) return &e;
    return nullptr;
  }
  /// @return the entry named `name`; InputError naming the key, the value and every known name
  /// otherwise ("evaluation.type: unknown evaluator 'x' (known: a, b)").
  const Entry& get(const std::string& name) const {
    if (const Entry* e = find(name)) return *e;
    throw InputError("", key_, "unknown " + what_ + " '" + name + "' (known: " + namesText() + ")");
  }
  /// @return the names in listing order (what Check::oneOf takes).
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const Entry& e : entries_) out.push_back(e.name);
    return out;
  }
  /// @return the names joined by ", ".
  std::string namesText() const {
    std::string out;
    for (const Entry& e : entries_) out += (out.empty() ? "" : ", ") + e.name;
    return out;
  }
  const std::vector<Entry>& entries() const { return entries_; }
  const std::string& key() const { return key_; }

 private:
  std::string key_, what_;
  std::vector<Entry> entries_;
};

}  // namespace nbv
