//! VTK PolyData (.vtp, ASCII XML) of a state, for ParaView: one polyline per rod,
//! with per-point curvatures kappa1, kappa2, twist Omega (the average of the
//! strain samples at that node; an end node without a sample takes its
//! neighbour's) and the rod index.

use crate::response;
use crate::structure::{State, Structure};
use std::fmt::Write as _;
use std::path::Path;

/// The VTK PolyData document (.vtp, ASCII XML) of state `st` of `s`: one polyline per rod
/// through its nodes (world coordinates), with the point data `kappa1`, `kappa2`, `omega`
/// (the mean of the strain samples at the node; an end node without one takes its
/// neighbour's) and `rod` (the rod's index in the structure).
pub fn polydata(s: &Structure, st: &State) -> String {
    polydata_with(s, st, &[])
}

/// [`polydata`] with further per-point vector fields (name, one value per
/// point of the structure, world axes).
pub fn polydata_with(s: &Structure, st: &State, vectors: &[(&str, Vec<[f64; 3]>)]) -> String {
    let mut pts = String::new();
    let mut conn = String::new();
    let mut offs = String::new();
    let mut fields: [String; 4] = Default::default();
    let mut count = 0usize;
    for (r, rod) in s.rods.iter().enumerate() {
        let samples = response::rod_strains(s, st, r);
        let n = rod.points.len();
        let mut node_strain: Vec<Option<[f64; 3]>> = vec![None; n];
        for (k, sk) in rod.s_nodes.iter().enumerate() {
            let at: Vec<&[f64; 3]> = samples
                .iter()
                .filter(|x| (x.0 - sk).abs() <= 1e-12 * rod.length)
                .map(|x| &x.1)
                .collect();
            if !at.is_empty() {
                let m = at.len() as f64;
                node_strain[k] = Some([0, 1, 2].map(|i| at.iter().map(|v| v[i]).sum::<f64>() / m));
            }
        }
        for k in 0..n {
            if node_strain[k].is_none() {
                node_strain[k] = node_strain[if k == 0 { 1.min(n - 1) } else { k - 1 }];
            }
        }
        for (k, &p) in rod.points.iter().enumerate() {
            let x = st.x[p];
            let _ = write!(pts, "{} {} {} ", x[0], x[1], x[2]);
            let _ = write!(conn, "{} ", count + k);
            let v = node_strain[k].unwrap_or([0.0; 3]);
            for i in 0..3 {
                let _ = write!(fields[i], "{} ", v[i]);
            }
            let _ = write!(fields[3], "{r} ");
        }
        count += n;
        let _ = write!(offs, "{count} ");
    }
    let names = ["kappa1", "kappa2", "omega"];
    let mut pd = String::new();
    for (i, name) in names.iter().enumerate() {
        let _ = writeln!(
            pd,
            "<DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">{}</DataArray>",
            fields[i]
        );
    }
    let _ = writeln!(
        pd,
        "<DataArray type=\"Int32\" Name=\"rod\" format=\"ascii\">{}</DataArray>",
        fields[3]
    );
    for (name, values) in vectors {
        let mut v = String::new();
        for rod in &s.rods {
            for &p in &rod.points {
                let x = values[p];
                let _ = write!(v, "{} {} {} ", x[0], x[1], x[2]);
            }
        }
        let _ = writeln!(
            pd,
            "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">{v}</DataArray>"
        );
    }
    format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n\
<Piece NumberOfPoints=\"{count}\" NumberOfVerts=\"0\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n\
<PointData Scalars=\"kappa1\">\n{pd}</PointData>\n\
<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">{pts}</DataArray></Points>\n\
<Lines><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">{conn}</DataArray>\
<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">{offs}</DataArray></Lines>\n\
</Piece>\n</PolyData>\n</VTKFile>\n",
        s.rods.len()
    )
}

/// Write DIR/states/step_NNNN.vtp.
pub fn write_step(dir: &Path, index: usize, s: &Structure, st: &State) -> std::io::Result<()> {
    let d = dir.join("states");
    std::fs::create_dir_all(&d)?;
    std::fs::write(d.join(format!("step_{index:04}.vtp")), polydata(s, st))
}

/// Write DIR/states/critical_NN.vtp: the state at critical point `index` with
/// its null vector (on the unknowns) as the point field `null_vector` (the
/// nodes' displacement components; prescribed ones zero).
pub fn write_critical(
    dir: &Path,
    index: usize,
    s: &Structure,
    st: &State,
    null_vector: &[f64],
) -> std::io::Result<()> {
    let field = s.dofs.position_field(null_vector);
    let dir = dir.join("states");
    std::fs::create_dir_all(&dir)?;
    std::fs::write(
        dir.join(format!("critical_{index:02}.vtp")),
        polydata_with(s, st, &[("null_vector", field)]),
    )
}
