//! Compressible orifice flow through one valve: the ideal-gas nozzle with choking, linearized
//! near equal pressures.

/// Compressible orifice flow: the ideal-gas nozzle (Saint-Venant-Wantzel) with choking, mass flow
/// per unit effective area [kg/(s m^2)] from absolute `p_up` to absolute `p_down <= p_up`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Nozzle {
    k: f64,
    /// `R T` of the gas [J/kg].
    pub(super) rt: f64,
    critical_ratio: f64,
    choked_coefficient: f64,
    subsonic_coefficient: f64,
    laminar_ratio: f64,
    laminar_flow: f64,
}

impl Nozzle {
    pub(super) fn new(k: f64, rt: f64, laminar_ratio: f64) -> Self {
        let critical_ratio = (2.0 / (k + 1.0)).powf(k / (k - 1.0));
        let choked_coefficient =
            (k / rt).sqrt() * (2.0 / (k + 1.0)).powf((k + 1.0) / (2.0 * (k - 1.0)));
        let subsonic_coefficient = (2.0 * k / ((k - 1.0) * rt)).sqrt();
        let mut n = Nozzle {
            k,
            rt,
            critical_ratio,
            choked_coefficient,
            subsonic_coefficient,
            laminar_ratio,
            laminar_flow: 0.0,
        };
        n.laminar_flow = n.psi_nozzle(laminar_ratio);
        n
    }
    /// Flow per unit area per unit upstream pressure at ratio `r` (ideal nozzle).
    fn psi_nozzle(&self, r: f64) -> f64 {
        if r <= self.critical_ratio {
            self.choked_coefficient
        } else {
            let k = self.k;
            let x = r.powf(2.0 / k) - r.powf((k + 1.0) / k);
            self.subsonic_coefficient * x.max(0.0).sqrt()
        }
    }
    /// Flow per unit area per unit upstream pressure, linear to zero above the laminar ratio.
    fn psi(&self, r: f64) -> f64 {
        if r >= 1.0 {
            0.0
        } else if r > self.laminar_ratio {
            self.laminar_flow * (1.0 - r) / (1.0 - self.laminar_ratio)
        } else {
            self.psi_nozzle(r)
        }
    }
    /// Signed mass flow per unit area from `pa` to `pb` (absolute) [kg/(s m^2)].
    pub(super) fn flow(&self, pa: f64, pb: f64) -> f64 {
        if pa >= pb {
            if pa <= 0.0 {
                return 0.0;
            }
            pa * self.psi(pb / pa)
        } else {
            if pb <= 0.0 {
                return 0.0;
            }
            -pb * self.psi(pa / pb)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Nozzle;

    #[test]
    fn nozzle_flow_is_continuous_at_the_critical_and_laminar_ratios() {
        let n = Nozzle::new(1.4, 287.05 * 293.15, 0.999);
        let rc = n.critical_ratio;
        assert!((rc - 0.5283).abs() < 1e-3);
        let a = n.psi(rc - 1e-9);
        let b = n.psi(rc + 1e-9);
        assert!((a - b).abs() < 1e-6 * a, "{a} {b}");
        let a = n.psi(0.999 - 1e-12);
        let b = n.psi(0.999 + 1e-12);
        assert!((a - b).abs() < 1e-6 * a, "{a} {b}");
        assert_eq!(n.psi(1.0), 0.0);
        // Flow reverses with the pressure difference.
        assert!(n.flow(2e5, 1e5) > 0.0 && n.flow(1e5, 2e5) < 0.0);
        assert!((n.flow(2e5, 1e5) + n.flow(1e5, 2e5)).abs() < 1e-12);
    }
}
