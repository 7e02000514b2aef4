//! SI scaling of the nondimensional results (README, "Topics"; docs/architecture.md, "The lockstep, per revolution k"): the physics runs
//! on Omega, m and R; messages carry SI.

/// The scaling block of the params file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scaling {
    /// Rotor radius R, m.
    pub radius_m: f64,
    /// Rotor speed Omega, rad/s.
    pub omega_rad_s: f64,
    /// Blade mass per length m, kg/m.
    pub mass_per_length_kg_m: f64,
    /// Air density rho, kg/m^3.
    pub air_density_kg_m3: f64,
    /// Speed of sound, m/s.
    pub speed_of_sound_m_s: f64,
}

impl Scaling {
    /// Force unit m Omega^2 R^2, N.
    pub fn force(&self) -> f64 {
        self.mass_per_length_kg_m * self.omega_rad_s.powi(2) * self.radius_m.powi(2)
    }
    /// Moment unit m Omega^2 R^3, N m.
    pub fn moment(&self) -> f64 {
        self.force() * self.radius_m
    }
    /// Power unit m Omega^3 R^3, W.
    pub fn power(&self) -> f64 {
        self.moment() * self.omega_rad_s
    }
    /// Seconds of simulated time for azimuth psi (rad).
    pub fn time(&self, psi: f64) -> f64 {
        psi / self.omega_rad_s
    }
    /// Tip Mach number Omega R / a.
    pub fn tip_mach(&self) -> f64 {
        self.omega_rad_s * self.radius_m / self.speed_of_sound_m_s
    }
    /// Blade mass per length that makes the SI air density agree with the Lock number:
    /// gamma = rho a c R^4 / (m R^3 / 3), so m = 3 rho a c R / gamma = 3 rho a (c/R) R^2 / gamma.
    pub fn mass_from_lock(
        radius_m: f64,
        air_density: f64,
        lift_slope: f64,
        chord_over_r: f64,
        lock: f64,
    ) -> f64 {
        3.0 * air_density * lift_slope * chord_over_r * radius_m * radius_m / lock
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 1 on a Bo105-size rotor: m = 3 * 1.225 * 2 pi * 0.055 * 4.91^2 / 5.5 = 5.567 kg/m,
    /// and back: gamma = rho a c R^4 / (m R^3 / 3) = 5.5.
    #[test]
    fn blade_mass_from_lock_number() {
        let m = Scaling::mass_from_lock(4.91, 1.225, 2.0 * std::f64::consts::PI, 0.055, 5.5);
        assert!((m - 5.567).abs() < 1e-3, "{m}");
        let gamma = 1.225 * 2.0 * std::f64::consts::PI * 0.055 * 4.91 * 4.91f64.powi(4)
            / (m * 4.91f64.powi(3) / 3.0);
        assert!((gamma - 5.5).abs() < 1e-12);
    }
}
