// riverblock — the case-file schema (DESIGN.md §3).
//
// One declarative table describes every key a case file may hold: its type, unit, default (or
// that it is required), admissible range and a one-line description. The same table
//  * validates a parsed YAML tree (unknown key, missing key, wrong type, out-of-range value →
//    rb::InputError "file:line: key: reason"),
//  * fills in the defaults, so the rest of the program reads a complete, normalised tree and
//    no default is written twice, and
//  * generates the case-file reference (docs/case-reference.md, `riverblock schema`).
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace rb {

enum class Kind { Real, Int, Bool, String, Choice, RealVec, IntVec, Map, List };

/// How a key may be absent.
enum class Presence {
  Required,   ///< must be given
  Defaulted,  ///< absent → filled from `default_yaml` (scalars) or from the fields' defaults (maps)
  Optional,   ///< absent → the feature is off; nothing is filled in
};

struct Spec {
  std::string key;
  Kind kind = Kind::Real;
  Presence presence = Presence::Required;
  std::string default_yaml;  ///< YAML text of the default (Defaulted scalars)
  std::string unit;          ///< SI unit, "-" for dimensionless
  std::string doc;           ///< one-line description
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false, max_exclusive = false;
  std::vector<std::string> choices;  ///< Choice
  std::vector<Spec> fields;          ///< Map: its keys; List: the keys of each element
  /// List of tagged maps: element key `type` selects one of these field sets.
  std::vector<std::pair<std::string, std::vector<Spec>>> variants;
  std::string variant_doc;  ///< description of each variant, same order, joined by '\n'
};

/// 1-based line of a parsed YAML node in its file, 0 if unknown (for error messages).
int yaml_line(const YAML::Node& n);

/// The root of the riverblock case schema.
const Spec& case_schema();

/// Validate `root` against `schema` and fill in defaults in place. Throws rb::InputError naming
/// `file`, the dotted key path, the line and the reason.
void validate_and_fill(YAML::Node root, const Spec& schema, const std::string& file);

/// Markdown reference of the whole schema (every key, type, unit, default, range, meaning).
std::string schema_markdown(const Spec& schema);

}  // namespace rb
