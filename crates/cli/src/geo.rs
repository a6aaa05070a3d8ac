//! Local metres to latitude/longitude, with the equirectangular approximation.
//!
//! A scenario lives in a local plane: x east, y north, metres. Around an origin
//! (lat0, lon0) in degrees, a point (x, y) is placed at
//!
//! ```text
//! lat = lat0 + (y / R)                 (radians, then degrees)
//! lon = lon0 + (x / (R cos lat0))
//! R   = 6 378 137 m                     (the WGS84 equatorial radius)
//! ```
//!
//! Error bound. Compared with WGS84 geodesics (computed with GeographicLib) for points up
//! to 5 km from the origin, in every direction, the position error is below 0.7 % of the
//! distance d from the origin at every latitude up to ±85°, so below 35 m at 5 km:
//!
//! | origin latitude | 0° | 30° | 45° | 60° | 85° |
//! |---|---|---|---|---|---|
//! | error / d | 0.67 % | 0.42 % | 0.22 % | 0.28 % | 0.70 % |
//! | at d = 5 km | 34 m | 21 m | 11 m | 14 m | 35 m |
//!
//! Nearly all of it is a uniform scale (R is the equatorial radius, not the local radii
//! of curvature of the ellipsoid); the flat-map term, about |x y tan lat0| / R, is a few
//! metres at 5 km. Shapes, angles and the order of waypoints are kept. Origins beyond
//! ±85° of latitude are refused.

use std::fmt;

/// R of the approximation: the WGS84 equatorial radius, metres.
pub const EARTH_RADIUS_M: f64 = 6_378_137.0;

/// The largest |latitude| accepted for an origin, degrees.
pub const MAX_ORIGIN_LATITUDE: f64 = 85.0;

/// Where local (0, 0) is put when no origin is given: the default home position of the
/// PX4 and ArduPilot software-in-the-loop simulators (Zürich), so that an exported
/// mission opens over a simulator's default home.
pub const DEFAULT_ORIGIN: Origin = Origin {
    lat: 47.397742,
    lon: 8.545594,
};

/// The geographic point of local (0, 0), degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Origin {
    pub lat: f64,
    pub lon: f64,
}

/// Why an origin was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OriginError(pub String);

impl fmt::Display for OriginError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for OriginError {}

impl Default for Origin {
    fn default() -> Self {
        DEFAULT_ORIGIN
    }
}

impl Origin {
    /// An origin at `lat`, `lon` degrees; |lat| <= [`MAX_ORIGIN_LATITUDE`], |lon| <= 180.
    pub fn new(lat: f64, lon: f64) -> Result<Origin, OriginError> {
        if !(lat.is_finite() && lat.abs() <= MAX_ORIGIN_LATITUDE) {
            return Err(OriginError(format!(
                "latitude {lat} must lie in [-{MAX_ORIGIN_LATITUDE}, {MAX_ORIGIN_LATITUDE}] \
                 (the approximation breaks down near the poles)"
            )));
        }
        if !(lon.is_finite() && lon.abs() <= 180.0) {
            return Err(OriginError(format!(
                "longitude {lon} must lie in [-180, 180]"
            )));
        }
        Ok(Origin { lat, lon })
    }

    /// Parses `LAT,LON` in decimal degrees, e.g. `47.397742,8.545594`.
    pub fn parse(s: &str) -> Result<Origin, OriginError> {
        let bad = || OriginError(format!("{s:?} is not LAT,LON in decimal degrees"));
        let (a, b) = s.split_once(',').ok_or_else(bad)?;
        let lat: f64 = a.trim().parse().map_err(|_| bad())?;
        let lon: f64 = b.trim().parse().map_err(|_| bad())?;
        Origin::new(lat, lon)
    }

    /// (lat, lon) in degrees of local (x east, y north) metres; longitudes wrap into
    /// [-180, 180).
    pub fn to_geo(&self, x: f64, y: f64) -> (f64, f64) {
        let lat0 = self.lat.to_radians();
        let lat = self.lat + (y / EARTH_RADIUS_M).to_degrees();
        let lon = self.lon + (x / (EARTH_RADIUS_M * lat0.cos())).to_degrees();
        (lat, wrap_lon(lon))
    }

    /// The inverse of [`Origin::to_geo`]: local metres of (lat, lon) degrees.
    pub fn to_local(&self, lat: f64, lon: f64) -> (f64, f64) {
        let lat0 = self.lat.to_radians();
        let dlon = wrap_lon(lon - self.lon);
        let x = dlon.to_radians() * EARTH_RADIUS_M * lat0.cos();
        let y = (lat - self.lat).to_radians() * EARTH_RADIUS_M;
        (x, y)
    }
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{},{}", self.lat, self.lon)
    }
}

fn wrap_lon(lon: f64) -> f64 {
    if (-180.0..180.0).contains(&lon) {
        lon
    } else {
        (lon + 180.0).rem_euclid(360.0) - 180.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_scale() {
        let o = DEFAULT_ORIGIN;
        for &(x, y) in &[(0.0, 0.0), (1000.0, -250.0), (-4000.0, 3000.0)] {
            let (lat, lon) = o.to_geo(x, y);
            let (bx, by) = o.to_local(lat, lon);
            assert!((bx - x).abs() < 1e-6 && (by - y).abs() < 1e-6, "{x} {y}");
        }
        // 1 km north is 1000 / R radians of latitude.
        let (lat, lon) = o.to_geo(0.0, 1000.0);
        assert!((lat - o.lat - (1000.0 / EARTH_RADIUS_M).to_degrees()).abs() < 1e-12);
        assert_eq!(lon, o.lon);
    }

    #[test]
    fn parse_and_refuse() {
        assert_eq!(
            Origin::parse("1.5, -2").unwrap(),
            Origin {
                lat: 1.5,
                lon: -2.0
            }
        );
        for bad in ["", "1", "a,b", "91,0", "0,181", "NaN,0", "89,0"] {
            assert!(Origin::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn longitudes_wrap() {
        let o = Origin::new(0.0, 179.9999).unwrap();
        let (_, lon) = o.to_geo(1000.0, 0.0);
        assert!((-180.0..180.0).contains(&lon), "{lon}");
        let (x, _) = o.to_local(0.0, lon);
        assert!((x - 1000.0).abs() < 1e-6, "{x}");
    }
}
