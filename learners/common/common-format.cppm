module;
#include <string>
export module mimic.learners.common:format;

export namespace mimic::learners {

/// Python's repr() of a float: shortest round-trip digits, fixed notation when the decimal
/// exponent is in [-4, 16), otherwise "1e-05" style; integral values keep ".0"; "nan", "inf".
/// The course scripts print with repr, and mimic reproduces their lines character for character.
std::string python_repr(double value);

/// Python's "%.<digits>f" formatting (the course loss lines use %.8f and {:.6f}).
std::string fixed(double value, int digits);

/// Python's str(bool): "True" / "False".
std::string python_bool(bool value);

}  // namespace mimic::learners
