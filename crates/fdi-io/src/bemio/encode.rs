//! The HDF5 encoding of a [`Bemio`]: the datasets `writeBEMIOH5.m` writes, with the shapes
//! MATLAB gives them (module documentation of [`super`]) and its `description` and `units`
//! attributes.

use hdf5_writer::{AttributeBuilder, DatasetBuilder, Hdf5Builder, WriteOptions};

use super::{Bemio, DOFS_PER_BODY};
use crate::error::WriteError;

/// The datasets of the file, in the order `writeBEMIOH5` creates them.
struct Datasets(Vec<DatasetBuilder>);

impl Datasets {
    /// A float dataset with BEMIO's two attributes.
    fn numeric(
        &mut self,
        path: &str,
        shape: &[usize],
        values: &[f64],
        description: &str,
        units: &str,
    ) -> Result<(), WriteError> {
        let shape: Vec<u64> = shape.iter().map(|&d| d as u64).collect();
        let dataset = DatasetBuilder::typed_data(path, shape, values)
            .map_err(|e| WriteError::serialize(path, e))?
            .attribute(AttributeBuilder::fixed_string("description", description))
            .attribute(AttributeBuilder::fixed_string("units", units));
        self.0.push(dataset);
        Ok(())
    }

    /// A float dataset of zeros.
    fn zeros(
        &mut self,
        path: &str,
        shape: &[usize],
        description: &str,
        units: &str,
    ) -> Result<(), WriteError> {
        let len = shape.iter().product();
        self.numeric(path, shape, &vec![0.0; len], description, units)
    }

    /// A scalar fixed-length string, as `writeBEMIOH5`'s `writeH5Text` writes them.
    fn text(&mut self, path: &str, value: &str) -> Result<(), WriteError> {
        let value = value.replace('\0', " ");
        let dataset = DatasetBuilder::fixed_string_data(path, Vec::<u64>::new(), &[value])
            .map_err(|e| WriteError::serialize(path, e))?;
        self.0.push(dataset);
        Ok(())
    }
}

/// The HDF5 bytes of `bemio` (sizes checked by the caller).
pub(super) fn encode(bemio: &Bemio) -> Result<Vec<u8>, WriteError> {
    let n = bemio.n_dofs();
    let nf = bemio.omega.len();
    let nt = bemio.irf_t.len();
    let nw = bemio.irf_w.len();
    let ss = &bemio.state_space;
    let o = ss.max_order;
    let mut d = Datasets(Vec::new());

    d.text("bem_data/code", &bemio.code)?;
    d.text("bem_data/axes", &bemio.axes)?;
    let sp = "simulation_parameters";
    d.numeric(&format!("{sp}/scaled"), &[1, 1], &[0.0], "", "")?;
    d.numeric(&format!("{sp}/g"), &[1, 1], &[bemio.g], "Gravitational acceleration", "m/s^2")?;
    d.numeric(&format!("{sp}/rho"), &[1, 1], &[bemio.rho], "Water density", "kg/m^3")?;
    let periods: Vec<f64> = bemio.omega.iter().map(|w| 2.0 * std::f64::consts::PI / w).collect();
    d.numeric(&format!("{sp}/T"), &[nf, 1], &periods, "Wave periods", "s")?;
    d.numeric(&format!("{sp}/w"), &[nf, 1], &bemio.omega, "Wave frequencies", "rad/s")?;
    match bemio.water_depth {
        Some(h) => d.numeric(&format!("{sp}/water_depth"), &[1, 1], &[h], "Water depth", "m")?,
        None => d.text(&format!("{sp}/water_depth"), "infinite")?,
    }
    // One wave direction, 0°: fdi reads no excitation (the zeros below).
    let nh = 1;
    d.numeric(&format!("{sp}/wave_dir"), &[nh, 1], &[0.0], "Wave direction", "deg")?;

    let m = DOFS_PER_BODY;
    for (b, name) in bemio.bodies.iter().enumerate() {
        let p = format!("body{}/properties", b + 1);
        d.text(&format!("{p}/name"), name)?;
        let number = (b + 1) as f64;
        d.numeric(
            &format!("{p}/body_number"),
            &[1, 1],
            &[number],
            "Number of rigid body from the BEM simulation",
            "",
        )?;
        d.zeros(&format!("{p}/cb"), &[3, 1], "Center of buoyancy (unknown to fdi: zeros)", "m")?;
        d.zeros(&format!("{p}/cg"), &[3, 1], "Center of gravity (unknown to fdi: zeros)", "m")?;
        d.zeros(
            &format!("{p}/disp_vol"),
            &[1, 1],
            "Displaced volume (unknown to fdi: zero)",
            "m^3",
        )?;
        let first = (b * m) as f64;
        d.numeric(&format!("{p}/dof"), &[1, 1], &[m as f64], "Degrees of freedom", "")?;
        d.numeric(&format!("{p}/dof_start"), &[1, 1], &[first + 1.0], "Degrees of freedom", "")?;
        d.numeric(&format!("{p}/dof_end"), &[1, 1], &[first + m as f64], "Degrees of freedom", "")?;

        let h = format!("body{}/hydro_coeffs", b + 1);
        d.zeros(
            &format!("{h}/linear_restoring_stiffness"),
            &[m, m],
            "Hydrostatic stiffness matrix (normalized by rho*g; unknown to fdi: zeros)",
            "N/m",
        )?;
        d.numeric(
            &format!("{h}/added_mass/inf_freq"),
            &[m, n],
            body_rows(&bemio.a_inf, n, b),
            "Infinite frequency added mass (normalized by rho)",
            "kg",
        )?;
        d.numeric(
            &format!("{h}/added_mass/all"),
            &[m, n, nf],
            body_rows(&bemio.added_mass, n * nf, b),
            "Added mass (normalized by rho)",
            "kg",
        )?;
        for group in ["excitation", "excitation/scattering", "excitation/froude-krylov"] {
            for (part, units) in [("im", "N"), ("mag", "N"), ("phase", "rad"), ("re", "N")] {
                d.zeros(
                    &format!("{h}/{group}/{part}"),
                    &[m, nh, nf],
                    "Excitation force (normalized by rho*g; unknown to fdi: zeros)",
                    units,
                )?;
            }
        }
        let irf = format!("{h}/excitation/impulse_response_fun");
        d.zeros(&format!("{irf}/f"), &[m, nh, nt], "Impulse response function (zeros)", "")?;
        d.numeric(&format!("{irf}/t"), &[nt, 1], &bemio.irf_t, "Time vector", "s")?;
        d.numeric(&format!("{irf}/w"), &[nw, 1], &bemio.irf_w, "Frequencies", "rad/s")?;

        let rd = format!("{h}/radiation_damping");
        d.numeric(
            &format!("{rd}/all"),
            &[m, n, nf],
            body_rows(&bemio.damping, n * nf, b),
            "Radiation damping (normalized by rho*w)",
            "N-s/m",
        )?;
        let irf = format!("{rd}/impulse_response_fun");
        d.numeric(
            &format!("{irf}/K"),
            &[m, n, nt],
            body_rows(&bemio.irf_k, n * nt, b),
            "Impulse response function (normalized by rho)",
            "",
        )?;
        d.numeric(
            &format!("{irf}/t"),
            &[nt, 1],
            &bemio.irf_t,
            "Time vector for the impulse resonse function",
            "s",
        )?;
        d.numeric(
            &format!("{irf}/w"),
            &[nw, 1],
            &bemio.irf_w,
            "Interpolated frequencies used to compute the impulse response function",
            "rad/s",
        )?;
        let s = format!("{rd}/state_space");
        let order: Vec<f64> = body_rows(&ss.order, n, b).iter().map(|&v| v as f64).collect();
        d.numeric(
            &format!("{s}/A/all"),
            &[m, n, o, o],
            body_rows(&ss.a, n * o * o, b),
            "State Space A Coefficient",
            "",
        )?;
        d.numeric(
            &format!("{s}/B/all"),
            &[m, n, o, 1],
            body_rows(&ss.b, n * o, b),
            "State Space B Coefficient",
            "",
        )?;
        d.numeric(
            &format!("{s}/C/all"),
            &[m, n, 1, o],
            body_rows(&ss.c, n * o, b),
            "State Space C Coefficient (normalized by rho)",
            "",
        )?;
        d.zeros(&format!("{s}/D/all"), &[m, n], "State Space D Coefficient", "")?;
        d.numeric(
            &format!("{s}/K/all"),
            &[m, n, nt, 1],
            body_rows(&ss.k, n * nt, b),
            "State Space K Coefficient (impulse response, normalized by rho)",
            "",
        )?;
        d.numeric(&format!("{s}/it"), &[m, n], &order, "Order of state space realization", "")?;
        d.numeric(
            &format!("{s}/r2t"),
            &[m, n],
            body_rows(&ss.r2t, n, b),
            "State space curve fitting R**2 value",
            "",
        )?;
        d.numeric(
            &format!("{s}/conv"),
            &[m, n],
            body_rows(&ss.conv, n, b),
            "State space conversion status",
            "",
        )?;
    }

    let builder = d.0.into_iter().fold(Hdf5Builder::new(), Hdf5Builder::dataset);
    builder
        .into_plan()
        .and_then(|plan| plan.encode(WriteOptions::default()))
        .map_err(|e| WriteError::serialize("BEMIO HDF5 file", e))
}

/// The rows of body `b` of a matrix whose rows hold `per_row` values each.
fn body_rows<T>(values: &[T], per_row: usize, b: usize) -> &[T] {
    let start = b * DOFS_PER_BODY * per_row;
    &values[start..start + DOFS_PER_BODY * per_row]
}
