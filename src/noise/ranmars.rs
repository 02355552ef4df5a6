//! RanMars, the Marsaglia-Zaman "universal" generator that LAMMPS's `fix langevin` uses,
//! written to reproduce LAMMPS's draws bit for bit; how springnet draws from it:
//! docs/model.md, "The noise generators".

use super::NoiseState;
use thiserror::Error;

/// A seed LAMMPS would refuse.
#[derive(Debug, Error, PartialEq)]
#[error("noise seed {0} is outside LAMMPS's RanMars range 1..=900000000; use another --noise-seed")]
pub struct RanMarsError(pub u64);

/// The generator: 97 lagged values and a subtractive carry.
#[derive(Clone, Debug)]
pub struct RanMars {
    u: [f64; 98],
    i97: usize,
    j97: usize,
    c: f64,
    cd: f64,
    cm: f64,
    /// The second normal of the last polar-method pair, not yet handed out (LAMMPS's `save`
    /// flag and `second`).
    saved: Option<f64>,
}

impl RanMars {
    /// Seeds the generator as LAMMPS's constructor does, including the one discarded draw.
    pub fn new(seed: u64) -> Result<Self, RanMarsError> {
        if !(1..=900_000_000).contains(&seed) {
            return Err(RanMarsError(seed));
        }
        let seed = seed as i64;
        let ij = (seed - 1) / 30082;
        let kl = (seed - 1) - 30082 * ij;
        let mut i = (ij / 177) % 177 + 2;
        let mut j = ij % 177 + 2;
        let mut k = (kl / 169) % 178 + 1;
        let mut l = kl % 169;
        let mut u = [0.0; 98];
        for slot in u.iter_mut().skip(1) {
            let mut s = 0.0;
            let mut t = 0.5;
            for _ in 0..24 {
                let m = ((i * j) % 179) * k % 179;
                i = j;
                j = k;
                k = m;
                l = (53 * l + 1) % 169;
                if (l * m) % 64 >= 32 {
                    s += t;
                }
                t *= 0.5;
            }
            *slot = s;
        }
        let mut gen = RanMars {
            u,
            i97: 97,
            j97: 33,
            c: 362436.0 / 16777216.0,
            cd: 7654321.0 / 16777216.0,
            cm: 16777213.0 / 16777216.0,
            saved: None,
        };
        gen.uniform();
        Ok(gen)
    }

    /// A uniform number in (0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        let mut uni = self.u[self.i97] - self.u[self.j97];
        if uni < 0.0 {
            uni += 1.0;
        }
        self.u[self.i97] = uni;
        self.i97 -= 1;
        if self.i97 == 0 {
            self.i97 = 97;
        }
        self.j97 -= 1;
        if self.j97 == 0 {
            self.j97 = 97;
        }
        self.c -= self.cd;
        if self.c < 0.0 {
            self.c += self.cm;
        }
        uni -= self.c;
        if uni < 0.0 {
            uni += 1.0;
        }
        uni
    }

    /// A standard normal number by Marsaglia's polar method, as LAMMPS's `RanMars::gaussian`:
    /// pairs (2U - 1, 2U - 1) are drawn until 0 < r^2 < 1; the pair gives two normals, the
    /// second returned now, the first kept for the next call.
    pub fn gaussian(&mut self) -> f64 {
        if let Some(first) = self.saved.take() {
            return first;
        }
        loop {
            let v1 = 2.0 * self.uniform() - 1.0;
            let v2 = 2.0 * self.uniform() - 1.0;
            let rsq = v1 * v1 + v2 * v2;
            if rsq < 1.0 && rsq != 0.0 {
                let fac = (-2.0 * rsq.ln() / rsq).sqrt();
                self.saved = Some(v1 * fac);
                return v2 * fac;
            }
        }
    }

    /// The full state, for checkpoints.
    pub fn state(&self) -> NoiseState {
        NoiseState::RanMars {
            u: self.u.to_vec(),
            i97: self.i97,
            j97: self.j97,
            c: self.c,
            cd: self.cd,
            cm: self.cm,
            saved: self.saved,
        }
    }

    /// Rebuilds a generator from [`RanMars::state`]; `None` if the state is not a RanMars one.
    pub fn from_state(state: &NoiseState) -> Option<Self> {
        match state {
            NoiseState::RanMars {
                u,
                i97,
                j97,
                c,
                cd,
                cm,
                saved,
            } if u.len() == 98 && (1..=97).contains(i97) && (1..=97).contains(j97) => {
                let mut arr = [0.0; 98];
                arr.copy_from_slice(u);
                Some(RanMars {
                    u: arr,
                    i97: *i97,
                    j97: *j97,
                    c: *c,
                    cd: *cd,
                    cm: *cm,
                    saved: *saved,
                })
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_uniforms_for_seed_12345_match_lammps() {
        let mut r = RanMars::new(12345).unwrap();
        assert_eq!(r.uniform(), 0.8699530959129333);
        assert_eq!(r.uniform(), 0.010425925254821777);
        assert_eq!(r.uniform(), 0.29356783628463745);
        assert_eq!(r.uniform(), 0.02064281702041626);
    }

    #[test]
    fn seeds_outside_lammps_range_are_refused() {
        assert!(RanMars::new(0).is_err());
        assert!(RanMars::new(900_000_001).is_err());
        assert!(RanMars::new(900_000_000).is_ok());
    }

    #[test]
    fn state_round_trip_continues_the_stream() {
        let mut a = RanMars::new(777).unwrap();
        for _ in 0..500 {
            a.uniform();
        }
        let mut b = RanMars::from_state(&a.state()).unwrap();
        for _ in 0..500 {
            assert_eq!(a.uniform(), b.uniform());
        }
        // Halfway through a polar pair: the kept normal survives the round trip.
        a.gaussian();
        let mut c = RanMars::from_state(&a.state()).unwrap();
        for _ in 0..501 {
            assert_eq!(a.gaussian().to_bits(), c.gaussian().to_bits());
        }
    }

    #[test]
    fn gaussians_pair_up_as_the_polar_method() {
        // The first two normals of a stream come from its first accepted uniform pair.
        let mut r = RanMars::new(12345).unwrap();
        let mut u = RanMars::new(12345).unwrap();
        let (v1, v2) = loop {
            let (v1, v2) = (2.0 * u.uniform() - 1.0, 2.0 * u.uniform() - 1.0);
            if v1 * v1 + v2 * v2 < 1.0 {
                break (v1, v2);
            }
        };
        let fac = (-2.0 * (v1 * v1 + v2 * v2).ln() / (v1 * v1 + v2 * v2)).sqrt();
        assert_eq!(r.gaussian(), v2 * fac);
        assert_eq!(r.gaussian(), v1 * fac);
        assert_eq!(
            r.uniform(),
            u.uniform(),
            "two normals used one accepted pair"
        );
    }
}
