//! Numbers as text in every file steerfeel writes: the shortest form that reads back to the same
//! `f64`, bit for bit (Ryu), with an exponent where it is shorter (`1e300`, `2.5e-7`) and no
//! `.0` on whole numbers (`5`, not `5.0`).

/// Writes numbers into one reused buffer.
#[derive(Default)]
pub struct NumberText {
    buffer: ryu::Buffer,
}

impl NumberText {
    /// A formatter.
    pub fn new() -> Self {
        Self::default()
    }

    /// `x` as the shortest text that parses back to `x` (`NaN`, `inf`, `-inf` when not finite).
    pub fn format(&mut self, x: f64) -> &str {
        let text = self.buffer.format(x);
        text.strip_suffix(".0").unwrap_or(text)
    }
}

/// `x` as the shortest text that parses back to `x` ([`NumberText`], allocating).
pub fn number_text(x: f64) -> String {
    NumberText::new().format(x).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_bit_for_bit_in_their_shortest_form() {
        let cases = [
            (0.0, "0"),
            (5.0, "5"),
            (-3.0, "-3"),
            (0.001, "0.001"),
            (0.1 + 0.2, "0.30000000000000004"),
            (1e300, "1e300"),
            (2.5e-7, "2.5e-7"),
            (1.0307352544890187e301, "1.0307352544890187e301"),
            (f64::MIN_POSITIVE, "2.2250738585072014e-308"),
        ];
        for (x, text) in cases {
            assert_eq!(number_text(x), text);
            assert_eq!(text.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{text}");
        }
        assert_eq!(number_text(f64::NAN), "NaN");
        assert_eq!(number_text(f64::NEG_INFINITY), "-inf");
    }
}
