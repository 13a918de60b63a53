module;
#include <string>
#include <string_view>
// Internal partition: Python's json module writes NaN, Infinity and -Infinity as bare tokens,
// which strict JSON parsers (nlohmann) reject. These helpers bridge the two.
module mimic.data:pyjson;

namespace mimic::data::pyjson {

/// Rewrites bare NaN / Infinity / -Infinity tokens outside strings as the JSON strings "NaN",
/// "Infinity", "-Infinity", so a strict parser accepts the text; number readers map them back.
std::string quote_specials(std::string_view text);

/// A double as Python's json.dumps writes it: "Infinity", "-Infinity", "NaN", or a number that
/// parses back to the same double.
std::string number(double value);

/// Parses "Infinity" / "-Infinity" / "NaN" (as produced by quote_specials); false for other text.
bool special_value(std::string_view text, double& out);

}  // namespace mimic::data::pyjson
