//! The typed errors of every calibration procedure.

use core::fmt;

/// Why a calibration could not be computed. No procedure of this crate panics or returns a
/// non-finite profile: it returns one of these instead.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CalibError {
    /// Fewer usable samples (or still orientations) than the unknowns of the model need.
    TooFewSamples {
        /// Usable samples seen.
        have: u32,
        /// Samples the model needs at least.
        need: u32,
    },
    /// The accumulated sums are not finite (an input overflowed them).
    NonFinite,
    /// The samples have no spread (e.g. all equal): nothing can be fitted.
    Degenerate,
    /// The orientations seen do not constrain the model. `weakest_axis` is the (sensor-frame)
    /// direction along which the normalised samples barely varied; `ratio` is the smallest
    /// eigenvalue of their direction covariance (1/3 for a full sphere, 0 for a plane).
    InsufficientCoverage {
        /// Unit vector, sensor frame.
        weakest_axis: [f64; 3],
        /// Smallest direction-covariance eigenvalue.
        ratio: f64,
    },
    /// The fitted field strength is outside the plausible range given in the options.
    FieldStrengthImplausible {
        /// The fitted field strength, input units.
        got: f64,
    },
    /// The board was never still long enough during the allowed time.
    NeverStill,
    /// The mean accelerometer reading is not close to gravity along one axis (board not level,
    /// or wrong gravity constant).
    NotLevel,
    /// Six-face accelerometer calibration: the still orientations seen (bit `2·axis + (1 if the
    /// axis pointed down)`) do not determine the 12-parameter model.
    MissingOrientations {
        /// Bitmask of the faces seen.
        seen: u8,
    },
    /// Bias-versus-temperature fit: the temperature did not vary enough.
    TemperatureSpanTooSmall,
    /// Scale-factor calibration: the measured rotation is (almost) zero.
    ZeroRotation,
}

impl fmt::Display for CalibError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::TooFewSamples { have, need } => write!(f, "too few usable samples: {have}, need at least {need}"),
            Self::NonFinite => f.write_str("accumulated sums are not finite"),
            Self::Degenerate => f.write_str("samples have no spread (all equal?)"),
            Self::InsufficientCoverage { weakest_axis: a, ratio } => write!(
                f,
                "orientation coverage too small (smallest direction variance {ratio:.4}); samples barely varied along \
                 sensor axis ({:.2}, {:.2}, {:.2})",
                a[0], a[1], a[2]
            ),
            Self::FieldStrengthImplausible { got } => write!(
                f,
                "fitted field strength {got:.3} is implausible (a board that translated without turning?)"
            ),
            Self::NeverStill => f.write_str("the board was never still"),
            Self::NotLevel => f.write_str("accelerometer mean is not gravity along one axis (board not level?)"),
            Self::MissingOrientations { seen } => {
                write!(
                    f,
                    "still orientations seen (face mask {seen:#08b}) do not determine the model"
                )
            }
            Self::TemperatureSpanTooSmall => f.write_str("temperature span too small for a bias-temperature fit"),
            Self::ZeroRotation => f.write_str("measured rotation is zero"),
        }
    }
}
