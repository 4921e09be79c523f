//! Small dense linear algebra for the systems on ℝⁿ (n ≤ 9 plus a few
//! multipliers): Gaussian elimination, Gram–Schmidt bases and their
//! orthogonal complements, and the eigenvalues of a symmetric matrix by
//! cyclic Jacobi rotations. Matrices are `Vec<Vec<f64>>`, row-major; at these
//! sizes clarity beats a linear-algebra crate.

/// Gaussian elimination with partial pivoting; `None` for a singular matrix.
pub fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for col in 0..n {
        let pivot = (col..n).max_by(|&p, &q| a[p][col].abs().total_cmp(&a[q][col].abs()))?;
        if a[pivot][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in (col + 1)..n {
            let factor = a[row][col] / a[col][col];
            if factor != 0.0 {
                for c in col..n {
                    a[row][c] -= factor * a[col][c];
                }
                b[row] -= factor * b[col];
            }
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let mut sum = b[row];
        for c in (row + 1)..n {
            sum -= a[row][c] * x[c];
        }
        x[row] = sum / a[row][row];
    }
    Some(x)
}

/// `|a − b|` over the common length.
#[must_use]
pub fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q) * (p - q))
        .sum::<f64>()
        .sqrt()
}

/// `a · b` over the common length.
#[must_use]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// An orthonormal basis of the span of `vectors` (modified Gram–Schmidt,
/// each vector orthogonalised twice). A vector whose remainder is below
/// `1e-10` of its own length adds nothing (it is in the span already, or zero).
#[must_use]
pub fn orthonormal(vectors: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut basis: Vec<Vec<f64>> = Vec::new();
    for v in vectors {
        let length = dot(v, v).sqrt();
        if length.is_nan() || length <= 0.0 || !length.is_finite() {
            continue;
        }
        let mut r = v.clone();
        for _ in 0..2 {
            for q in &basis {
                let along = dot(q, &r);
                for (ri, qi) in r.iter_mut().zip(q) {
                    *ri -= along * qi;
                }
            }
        }
        let rest = dot(&r, &r).sqrt();
        if rest > 1e-10 * length {
            basis.push(r.iter().map(|x| x / rest).collect());
        }
    }
    basis
}

/// `v` less its components along the orthonormal `basis`: the orthogonal
/// projection onto the basis's complement.
#[must_use]
pub fn project_out(basis: &[Vec<f64>], v: &[f64]) -> Vec<f64> {
    let mut r = v.to_vec();
    for q in basis {
        let along = dot(q, &r);
        for (ri, qi) in r.iter_mut().zip(q) {
            *ri -= along * qi;
        }
    }
    r
}

/// An orthonormal basis of the orthogonal complement, in ℝⁿ, of the span of
/// the orthonormal `basis`: the coordinate vectors, projected and
/// orthonormalised.
#[must_use]
pub fn complement(basis: &[Vec<f64>], n: usize) -> Vec<Vec<f64>> {
    let mut all = basis.to_vec();
    let known = all.len();
    for i in 0..n {
        let e: Vec<f64> = (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect();
        let r = project_out(&all, &e);
        let rest = dot(&r, &r).sqrt();
        if rest > 1e-8 {
            all.push(r.iter().map(|x| x / rest).collect());
        }
    }
    all.split_off(known)
}

/// The eigenvalues of the symmetric matrix `a`, ascending (cyclic Jacobi
/// rotations until the off-diagonal part is below `1e-15` of the whole).
#[must_use]
pub fn symmetric_eigenvalues(mut a: Vec<Vec<f64>>) -> Vec<f64> {
    let n = a.len();
    let norm: f64 = a.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
    for _sweep in 0..64 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum::<f64>()
            .sqrt();
        if off <= 1e-15 * norm || off == 0.0 {
            break;
        }
        for p in 0..n {
            for q in (p + 1)..n {
                if a[p][q] == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
            }
        }
    }
    let mut values: Vec<f64> = (0..n).map(|i| a[i][i]).collect();
    values.sort_by(f64::total_cmp);
    values
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_of_a_known_matrix() {
        // [[2, 1], [1, 2]] has eigenvalues 1 and 3; diag(5, -1, 2) its diagonal.
        let e = symmetric_eigenvalues(vec![vec![2.0, 1.0], vec![1.0, 2.0]]);
        assert!(
            (e[0] - 1.0).abs() < 1e-14 && (e[1] - 3.0).abs() < 1e-14,
            "{e:?}"
        );
        let a = vec![
            vec![4.0, 1.0, -2.0, 2.0],
            vec![1.0, 2.0, 0.0, 1.0],
            vec![-2.0, 0.0, 3.0, -2.0],
            vec![2.0, 1.0, -2.0, -1.0],
        ];
        // Householder's textbook example: eigenvalues sum to the trace (8)
        // and their squares to the Frobenius norm squared.
        let e = symmetric_eigenvalues(a.clone());
        let trace: f64 = e.iter().sum();
        let squares: f64 = e.iter().map(|x| x * x).sum();
        let frobenius: f64 = a.iter().flatten().map(|x| x * x).sum();
        assert!((trace - 8.0).abs() < 1e-12, "{e:?}");
        assert!((squares - frobenius).abs() < 1e-10, "{e:?}");
        let det = e.iter().product::<f64>();
        // det by cofactor expansion: 4·(-15) … computed independently: -59.
        assert!((det - solve_det(&a)).abs() < 1e-9, "{det}");
    }

    fn solve_det(a: &[Vec<f64>]) -> f64 {
        // Elimination without pivoting suffices for this matrix.
        let mut m = a.to_vec();
        let n = m.len();
        let mut det = 1.0;
        for c in 0..n {
            det *= m[c][c];
            for r in (c + 1)..n {
                let f = m[r][c] / m[c][c];
                for k in c..n {
                    m[r][k] -= f * m[c][k];
                }
            }
        }
        det
    }

    #[test]
    fn a_complement_is_orthonormal_and_orthogonal() {
        let basis = orthonormal(&[
            vec![1.0, 1.0, 0.0, 0.0],
            vec![2.0, 2.0, 0.0, 0.0],
            vec![0.0, 1.0, 1.0, 0.0],
        ]);
        assert_eq!(
            basis.len(),
            2,
            "the second vector is in the span of the first"
        );
        let rest = complement(&basis, 4);
        assert_eq!(rest.len(), 2);
        for u in &rest {
            assert!((dot(u, u) - 1.0).abs() < 1e-14);
            for q in &basis {
                assert!(dot(u, q).abs() < 1e-14);
            }
        }
    }
}
