"""Properties of the results that hold whatever the program computes: the spectra integrate to
the variances (Eq. 57, by NumPy's trapezoid rule, not the library's quadrature), modal
correlation coefficients (Eq. 60) are symmetric with a unit diagonal and bounded by one, and
the named axes of to_xarray are the arrays'."""

import numpy as np

import spanwind as sw

trapezoid = getattr(np, "trapezoid", None) or np.trapz


def test_spectra_integrate_to_the_rms_and_correlations_are_coefficients(data):
    r = sw.Case.load(data / "suspension-12-modes/uniform.toml").sweep([30.0, 45.0])
    for i in range(len(r.speeds_m_s)):
        grid, spec = r.spectra(i)
        assert np.all(np.diff(grid) > 0) and np.all(spec >= 0)
        var = trapezoid(spec, grid, axis=-1)
        np.testing.assert_allclose(np.sqrt(var), r.rms[i, :, :, 0], rtol=0.01)
        mu = r.modal_correlation(i)
        assert mu.shape == (3, 12, 12)
        np.testing.assert_allclose(mu, np.swapaxes(mu, 1, 2), atol=1e-12)
        np.testing.assert_allclose(np.diagonal(mu, axis1=1, axis2=2), 1.0, atol=1e-9)
        assert np.all(np.abs(mu) <= 1.0 + 1e-9)
    # Combined (Eq. 119) is at least each mechanism's RMS.
    m = r.mechanisms("rms")
    assert np.all(m[..., 3, :] >= m[..., :3, :].max(axis=-2) * (1 - 1e-12))


def test_to_xarray_has_the_named_axes(data):
    r = sw.Case.load(data / "typical-section/case.toml").sweep()
    ds = r.to_xarray()
    assert ds["rms"].dims == ("speed_m_s", "node", "dof", "order")
    assert list(ds["dof"].values) == list(sw.DOFS)
    np.testing.assert_array_equal(ds["rms"].values, r.rms)
    sel = ds["rms"].sel(dof="eta", order="displacement").values
    np.testing.assert_array_equal(sel, r.rms[:, :, 1, 0])
