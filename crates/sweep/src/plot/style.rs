//! How the plots name and colour things: a fixed colour per gait class,
//! the paper's symbol and unit of a field, and axis labels.

/// An sRGB colour, 8 bits per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// As CSS writes it: `#rrggbb`.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// Colour of a gait class (a fixed map so every plot agrees): the
/// Okabe–Ito palette, which readers with any common colour-vision
/// deficiency can tell apart; the maps add [`class_letter`] too.
pub fn class_colour(class: &str) -> Rgb {
    match class {
        "walk" => Rgb(0, 114, 178),
        "pendular_run" => Rgb(0, 158, 115),
        "run" => Rgb(213, 94, 0),
        "grounded_run" => Rgb(230, 159, 0),
        "skip" => Rgb(86, 180, 233),
        "gallop" => Rgb(204, 121, 167),
        "hop" => Rgb(240, 228, 66),
        _ => Rgb(153, 153, 153),
    }
}

/// The letter (or two) that marks a gait class on a map's cells, so the
/// class reads without its colour: in print, in grey, to any eye.
pub fn class_letter(class: &str) -> &'static str {
    match class {
        "walk" => "W",
        "pendular_run" => "P",
        "run" => "R",
        "grounded_run" => "G",
        "skip" => "S",
        "gallop" => "Ga",
        "hop" => "H",
        _ => "?",
    }
}

/// Fields given in the paper's non-dimensional units (leg length, body
/// mass and g set to 1).
const NON_DIMENSIONAL: [&str; 19] = [
    "speed",
    "V",
    "stride_length",
    "stride",
    "D",
    "max_leg_force",
    "F_max",
    "fmax",
    "max_leg_length",
    "l_max",
    "lmax",
    "min_leg_length",
    "lmin",
    "stiffness",
    "k",
    "model.stiffness",
    "min_stance_time",
    "max_knee_moment",
    "vmax",
];

/// The paper's symbol and the unit of a field (non-dimensional: leg length
/// l, body mass m and g are 1), e.g. `speed` → (`V`, `√(g l)`).
pub fn field_unit(field: &str) -> Option<(&'static str, &'static str)> {
    Some(match field {
        "speed" | "V" => ("V", "√(g l)"),
        "stride_length" | "stride" | "D" => ("D", "l"),
        "max_leg_force" | "F_max" | "fmax" => ("F_max", "m g"),
        "max_leg_length" | "l_max" | "lmax" => ("l_max", "l"),
        "min_leg_length" | "lmin" => ("l_min", "l"),
        "stiffness" | "k" | "model.stiffness" => ("k", "m g / l"),
        "min_stance_time" => ("ε_t", "√(l/g)"),
        "max_knee_moment" => ("M_max", "m g l"),
        "vmax" => ("v_max", "√(g l)"),
        "force_rate_max" => ("Ḟ_max", "m g / √(l/g)"),
        _ => return None,
    })
}

/// Axis label of a field: its name, plus the unit convention where it applies.
pub fn axis_label(field: &str) -> String {
    if NON_DIMENSIONAL.contains(&field) {
        format!("{field} (non-dimensional: leg length, mass, g = 1)")
    } else {
        field.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_class_has_its_own_letter() {
        let classes = gaitopt::gait::GaitClass::ALL.map(|c| c.name());
        let letters: std::collections::BTreeSet<&str> =
            classes.iter().map(|c| class_letter(c)).collect();
        assert_eq!(letters.len(), classes.len());
    }

    #[test]
    fn labels_state_the_units_where_they_apply() {
        assert_eq!(
            axis_label("speed"),
            "speed (non-dimensional: leg length, mass, g = 1)"
        );
        assert_eq!(axis_label("intervals"), "intervals");
    }
}
