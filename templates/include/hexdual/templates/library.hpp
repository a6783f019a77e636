// The template library: the stored templates of templates/data (the six 2-refinement
// templates a-f of thesis Figure 3-1 and the 3-refinement baseline), found by name or by
// pattern.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hexdual/templates/template.hpp"

namespace hexdual::templates {

/// The directory the library is read from: $HEXDUAL_TEMPLATE_DIR if set, else the
/// source tree's templates/data compiled in.
[[nodiscard]] std::string template_dir();

/// Every *.tmpl of `dir`, sorted by file name; throws ParseError on a bad file, Error on a
/// missing directory or a name used twice.
[[nodiscard]] std::vector<Template> load_library(const std::string& dir);

/// load_library(template_dir()), read once (thread-safe).
[[nodiscard]] std::span<const Template> default_library();

/// The template named `name` in `library`, or nullptr.
[[nodiscard]] const Template* find_template(std::span<const Template> library, const std::string& name);

/// A template of `family` whose pattern is in the orbit of `target`, or nullptr.
[[nodiscard]] const Template* find_template_for(std::span<const Template> library, SplitPattern target,
                                                const std::string& family = "2-refinement");

}  // namespace hexdual::templates
