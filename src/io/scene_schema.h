// The scene schema, declared once: every key, its type, range, unit and documentation.
// Visitors walk it to parse and validate a TOML file, to write the resolved scene, and to print
// the reference documentation (docs/scene-format.md is generated from it).
#pragma once
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include "core/scene.h"

namespace drumsim {

// A closed/open interval for a numeric key.
struct Range {
  double lo = -1e308, hi = 1e308;
  bool lo_open = false, hi_open = false;
  static Range positive() { return {0, 1e308, true, false}; }
  static Range non_negative() { return {0, 1e308, false, false}; }
  static Range between(double a, double b) { return {a, b, false, false}; }
  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string describe() const;
};

class SchemaVisitor {
 public:
  virtual ~SchemaVisitor() = default;
  // Keys visited while inactive do not apply to this scene (e.g. fill when count is given); the
  // writer comments them out so the resolved scene reads back without conflicts.
  virtual void set_active(bool) {}
  // Tables: fields between begin_table/end_table live in that table.
  virtual void begin_table(const char* name, const char* doc) = 0;
  virtual void end_table() = 0;
  // Arrays of tables ([[planes]]): the visitor sets the element count (parse) or reads it.
  using ElementVisit = void (*)(SchemaVisitor&, Scene&, std::size_t);
  virtual void table_array(const char* name, const char* doc, Scene& s,
                           std::size_t (*size)(const Scene&), void (*resize)(Scene&, std::size_t),
                           ElementVisit visit_element) = 0;

  virtual void number(const char* key, double& v, Range r, const char* unit, const char* doc) = 0;
  virtual void integer(const char* key, int& v, Range r, const char* doc) = 0;
  virtual void seed(const char* key, std::uint64_t& v, const char* doc) = 0;
  virtual void boolean(const char* key, bool& v, const char* doc) = 0;
  virtual void text(const char* key, std::string& v, const char* doc) = 0;
  virtual void vec3(const char* key, Vec3& v, const char* unit, const char* doc) = 0;
  virtual void int_list(const char* key, std::vector<int>& v, const char* doc) = 0;
  // An enumeration stored as its index in `names`.
  virtual void choice(const char* key, int& v, std::initializer_list<const char*> names,
                      const char* doc) = 0;
  // A number, or the string "auto" (stored as 0).
  virtual void number_or_auto(const char* key, double& v, Range r, const char* unit,
                              const char* doc) = 0;
  // A named mode (index in `names`) or an explicit vector (mode = vector_mode).
  virtual void vec3_or_choice(const char* key, Vec3& v, int& mode,
                              std::initializer_list<const char*> names, int vector_mode,
                              const char* unit, const char* doc) = 0;
};

// Walks every key of the scene schema.
void visit_scene(SchemaVisitor& v, Scene& s);

}  // namespace drumsim
