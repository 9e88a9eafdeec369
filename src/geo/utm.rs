//! Universal Transverse Mercator on the WGS84 ellipsoid: Krüger's series to the third order in
//! the third flattening `n` (Karney 2011, "Transverse Mercator with an accuracy of a few
//! nanometres", eqs. 35-36), within a millimetre of PROJ inside a zone (checked in the tests).

const A: f64 = 6_378_137.0;
const F: f64 = 1.0 / 298.257_223_563;
const K0: f64 = 0.9996;
const FALSE_EASTING: f64 = 500_000.0;
const FALSE_NORTHING_SOUTH: f64 = 10_000_000.0;

fn third_flattening() -> f64 {
    F / (2.0 - F)
}

/// Rectifying radius `A` of the series.
fn rectifying_radius(n: f64) -> f64 {
    let n2 = n * n;
    A / (1.0 + n) * (1.0 + n2 / 4.0 + n2 * n2 / 64.0 + n2 * n2 * n2 / 256.0)
}

fn alpha(n: f64) -> [f64; 3] {
    let (n2, n3) = (n * n, n * n * n);
    [
        n / 2.0 - 2.0 * n2 / 3.0 + 5.0 * n3 / 16.0,
        13.0 * n2 / 48.0 - 3.0 * n3 / 5.0,
        61.0 * n3 / 240.0,
    ]
}

fn beta(n: f64) -> [f64; 3] {
    let (n2, n3) = (n * n, n * n * n);
    [
        n / 2.0 - 2.0 * n2 / 3.0 + 37.0 * n3 / 96.0,
        n2 / 48.0 + n3 / 15.0,
        17.0 * n3 / 480.0,
    ]
}

fn delta(n: f64) -> [f64; 3] {
    let (n2, n3) = (n * n, n * n * n);
    [
        2.0 * n - 2.0 * n2 / 3.0 - 2.0 * n3,
        7.0 * n2 / 3.0 - 8.0 * n3 / 5.0,
        56.0 * n3 / 15.0,
    ]
}

fn central_meridian(zone: u8) -> f64 {
    (f64::from(zone) * 6.0 - 183.0).to_radians()
}

/// Easting and northing (metres) of a longitude and latitude (degrees) in UTM `zone`.
pub fn forward(zone: u8, north: bool, lon: f64, lat: f64) -> (f64, f64) {
    let n = third_flattening();
    let a_r = rectifying_radius(n);
    let (phi, lambda) = (lat.to_radians(), lon.to_radians() - central_meridian(zone));
    let e = (F * (2.0 - F)).sqrt();
    let s = phi.sin();
    let t = (s.atanh() - e * (e * s).atanh()).sinh();
    let xi = t.atan2(lambda.cos());
    let eta = (lambda.sin() / (1.0 + t * t).sqrt()).atanh();
    let (mut x, mut y) = (xi, eta);
    for (j, a) in alpha(n).iter().enumerate() {
        let k = 2.0 * (j + 1) as f64;
        x += a * (k * xi).sin() * (k * eta).cosh();
        y += a * (k * xi).cos() * (k * eta).sinh();
    }
    let easting = FALSE_EASTING + K0 * a_r * y;
    let northing = K0 * a_r * x + if north { 0.0 } else { FALSE_NORTHING_SOUTH };
    (easting, northing)
}

/// Longitude and latitude (degrees) of an easting and northing (metres) in UTM `zone`.
pub fn inverse(zone: u8, north: bool, easting: f64, northing: f64) -> (f64, f64) {
    let n = third_flattening();
    let a_r = rectifying_radius(n);
    let northing = if north {
        northing
    } else {
        northing - FALSE_NORTHING_SOUTH
    };
    let xi = northing / (K0 * a_r);
    let eta = (easting - FALSE_EASTING) / (K0 * a_r);
    let (mut xp, mut yp) = (xi, eta);
    for (j, b) in beta(n).iter().enumerate() {
        let k = 2.0 * (j + 1) as f64;
        xp -= b * (k * xi).sin() * (k * eta).cosh();
        yp -= b * (k * xi).cos() * (k * eta).sinh();
    }
    let chi = (xp.sin() / yp.cosh()).asin();
    let mut phi = chi;
    for (j, d) in delta(n).iter().enumerate() {
        let k = 2.0 * (j + 1) as f64;
        phi += d * (k * chi).sin();
    }
    let lambda = yp.sinh().atan2(xp.cos());
    (
        (lambda + central_meridian(zone)).to_degrees(),
        phi.to_degrees(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_points_and_round_trip() {
        // 60.1704 N 24.9522 E (Helsinki) in zone 35N, as PROJ 9 (pyproj, EPSG:4326 to
        // EPSG:32635) gives it: 386 378.5766 E, 6 672 150.2218 N.
        let (e, n) = forward(35, true, 24.9522, 60.1704);
        assert!(
            (e - 386_378.576_583).abs() < 1e-3 && (n - 6_672_150.221_848).abs() < 1e-3,
            "{e} {n}"
        );
        // 36.6 N 84.25 W (Jacksboro) in zone 16N, and 33.9 S 15.3 E in zone 33S (PROJ).
        let (e, n) = forward(16, true, -84.25, 36.6);
        assert!(
            (e - 745_987.456_511).abs() < 1e-3 && (n - 4_054_021.806_846).abs() < 1e-3,
            "{e} {n}"
        );
        let (e, n) = forward(33, false, 15.3, -33.9);
        assert!(
            (e - 527_736.819_943).abs() < 1e-3 && (n - 6_248_891.233_091).abs() < 1e-3,
            "{e} {n}"
        );
        for &(zone, north, lon, lat) in &[
            (16u8, true, -84.25, 36.6),
            (35, true, 24.9, 60.2),
            (33, false, 15.3, -33.9),
        ] {
            let (e, n) = forward(zone, north, lon, lat);
            let (lon2, lat2) = inverse(zone, north, e, n);
            assert!(
                (lon - lon2).abs() < 1e-8 && (lat - lat2).abs() < 1e-8,
                "{lon} {lat} -> {lon2} {lat2}"
            );
        }
        // On the central meridian at the equator: the false easting, northing 0.
        let (e, n) = forward(31, true, 3.0, 0.0);
        assert!((e - 500_000.0).abs() < 1e-6 && n.abs() < 1e-6);
    }
}
