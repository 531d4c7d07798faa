#pragma once
// The one reader of a number written as text in a data file: a CSV cell
// (lib/table.h ReadCsv and the grid header, lib/modal_data.h ReadModalCsv)
// or a fixed-column field of a NASTRAN punch card (lib/nastran_punch.h).
//
// The field is the whole number or it is not one:
//   * blanks (space, tab, CR, LF) around the text are ignored, so a
//     right-justified punch field or a hand-aligned CSV cell reads as written;
//   * one leading '+' is accepted (NASTRAN and spreadsheets write "+1.5E-03");
//     a sign after it ("+-1", "++1") is not;
//   * the rest is std::from_chars' general format (decimal, optional
//     exponent, no hexadecimal), locale-independent, and correctly rounded:
//     a number written with 17 significant digits reads back bit for bit;
//   * anything after the number ("1.5x", "1 2") makes the field not a number,
//     and so does a value out of the range of double ("1e999").
// What from_chars also reads, "nan", "inf" and "infinity" (any case, with a
// '-' or the '+' above), is refused unless the caller asks for it with
// NonFinite::kAccept: ReadCsv does, to say "must be finite" rather than
// "not a number".

#include <string_view>

namespace lvlin {

enum class NonFinite {
  kReject,  ///< nan and inf are not numbers (the default)
  kAccept,  ///< nan and inf are returned; the caller words its own refusal
};

/// Parses `text` as above into `value`. Returns false, leaving `value`
/// unspecified, if the field is not a number.
bool ParseDouble(std::string_view text, double& value, NonFinite non_finite = NonFinite::kReject);

}  // namespace lvlin
