"""*MAT_PLASTIC_KINEMATIC (MAT_003): kernel vs NumPy reference, single-point curves, erosion in the solver."""
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ribwork.solver import examples as ex
from ribwork.solver.materials import material_row
from ribwork.solver.materials.mat003 import mat003_plane_stress_update, mat003_update
from ribwork.solver.run import Simulation
from ribwork.solver.verification import uniaxial_stress_path as stress_path

sys.path.insert(0, str(Path(__file__).parent))  # --import-mode=importlib: reach the sibling reference module
from solver_reference import mat003_reference  # noqa: E402

E, NU, RHO, SIGY, ETAN = 200.0, 0.3, 7.85e-6, 0.25, 2.0  # steel-like, GPa
EP = E * ETAN / (E - ETAN)


def row(beta=0.0, src=0.0, srp=0.0, fs=1e20, vp=0.0):
    return material_row(ex.plastic_kinematic(1, RHO, E, NU, SIGY, ETAN, beta, src, srp, fs, vp))[1]


@pytest.mark.parametrize("beta,src", [(0.0, 0.0), (0.5, 0.0404), (1.0, 0.0404)])
def test_kernel_matches_numpy_reference(beta, src):
    # reference: solver_reference.mat003_reference (Simo & Hughes Box 3.2 in tensor form); tolerance 1e-12
    rng = np.random.default_rng(4)
    p = row(beta, src, 5.0)
    sig, back, epsp = np.zeros(6), np.zeros(6), np.zeros(1)
    sig_r, back_r, ep_r = np.zeros(6), np.zeros(6), 0.0
    dt = 1e-3
    for _ in range(60):
        d = rng.standard_normal(6) * 2.0  # 1/ms
        mat003_update(p, d, dt, sig, back, epsp)
        sig_r, back_r, ep_r = mat003_reference(E, NU, SIGY, ETAN, beta, src, 5.0, d * dt, sig_r, back_r, ep_r, dt)
        np.testing.assert_allclose(sig, sig_r, rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(back, back_r, rtol=1e-12, atol=1e-13)
        assert epsp[0] == pytest.approx(ep_r, rel=1e-12, abs=1e-15)
    assert epsp[0] > 0.01  # the sequence really went plastic


def uniaxial_stress_path(p, strains):
    return stress_path(p, strains, nu=NU)


def test_bilinear_uniaxial_curve_exact():
    # reference: bilinear MAT_003 curve sigma = E eps, then SIGY + ETAN (eps - SIGY/E) (LS-DYNA Keyword Manual,
    # material 3, figure of the bilinear law); tolerance 1e-9 relative
    strains = np.linspace(0, 0.02, 81)[1:]
    for beta in (0.0, 1.0):
        s = uniaxial_stress_path(row(beta), strains)
        ref = np.where(strains <= SIGY / E, E * strains, SIGY + ETAN * (strains - SIGY / E))
        np.testing.assert_allclose(s, ref, rtol=1e-9)


def test_kinematic_vs_isotropic_reversal():
    # reference: uniaxial linear hardening after loading to eps_max and reversing to -eps_max:
    # kinematic (beta 0) reverse yield at sigma_max - 2 SIGY, isotropic (beta 1) at -sigma_max, both then with
    # slope ETAN (Lubliner, Plasticity Theory, sec. 3.3); tolerance 1e-9 relative
    emax = 0.02
    path = np.concatenate([np.linspace(0, emax, 81)[1:], np.linspace(emax, -emax, 161)[1:]])
    smax = SIGY + ETAN * (emax - SIGY / E)
    finals = {}
    for beta, s_rev in ((0.0, smax - 2 * SIGY), (1.0, -smax)):
        s = uniaxial_stress_path(row(beta), path)
        e_rev = emax - (smax - s_rev) / E
        finals[beta] = s[-1]
        assert s[-1] == pytest.approx(s_rev + ETAN * (-emax - e_rev), rel=1e-9)
    assert finals[1.0] < finals[0.0] - 0.05  # isotropic hardening gives a larger reverse stress


@pytest.mark.parametrize("rate_per_s", [1.0, 10.0, 100.0])
def test_cowper_symonds_scaling(rate_per_s):
    # reference: sigma_y = [1 + (rate/C)^(1/P)] (SIGY + beta E_p eps_p), C = 40.4 /s, P = 5 (Cowper-Symonds for
    # mild steel, Jones, Structural Impact, ch. 8); isochoric extension so the effective rate equals the
    # axial rate; rates converted 1 /s = 1e-3 /ms; tolerance 1 %
    c_ms, pexp = 40.4e-3, 5.0
    p = row(1.0, c_ms, pexp)
    rate = rate_per_s * 1e-3
    d = np.array([rate, -rate / 2, -rate / 2, 0, 0, 0])
    sig, back, epsp = np.zeros(6), np.zeros(6), np.zeros(1)
    dt = 0.02 / rate / 400  # reach 2 % strain in 400 steps
    for _ in range(400):
        mat003_update(p, d, dt, sig, back, epsp)
    seq = sig[0] - sig[1]
    factor = 1 + (rate / c_ms) ** (1 / pexp)
    assert seq == pytest.approx(factor * (SIGY + EP * epsp[0]), rel=0.01)
    assert factor > 1.4  # the rate effect is not negligible at these rates


def test_viscoplastic_vp1_converges_to_rate_law():
    # reference: with VP = 1 the plastic strain rate enters the Cowper-Symonds factor; in steady isochoric flow
    # d(eps_p)/dt approaches the applied rate (less the elastic share, about 1.5 % here); consistency 1e-6, rate 2 %
    c_ms, pexp, rate = 40.4e-3, 5.0, 0.01
    p = row(1.0, c_ms, pexp, vp=1.0)
    d = np.array([rate, -rate / 2, -rate / 2, 0, 0, 0])
    sig, back, epsp = np.zeros(6), np.zeros(6), np.zeros(1)
    dt = 0.05 / rate / 1000
    dep = 0.0
    for _ in range(1000):
        dep = mat003_update(p, d, dt, sig, back, epsp)
    pr = dep / dt
    assert sig[0] - sig[1] == pytest.approx((1 + (pr / c_ms) ** (1 / pexp)) * (SIGY + EP * epsp[0]), rel=1e-6)
    assert pr == pytest.approx(rate, rel=0.02)  # elastic share of the rate: eps_p rate < total rate


def test_plane_stress_update_zero_normal_stress():
    # reference: plane stress sigma_zz = 0 (shell layers); uniaxial path in-plane must follow the bilinear curve
    # when the in-plane lateral stress is also released; here check sigma_zz and equibiaxial yield:
    # equibiaxial plane stress yields at sigma_xx = sigma_yy = SIGY (von Mises); tolerance 1e-9
    p = row(1.0)
    sig, back, epsp, work = np.zeros(6), np.zeros(6), np.zeros(1), np.zeros(13)
    e_yield = SIGY * (1 - NU) / E  # equibiaxial elastic strain at yield
    steps = 100
    for _ in range(steps):
        d = np.array([e_yield / 50, e_yield / 50, 0, 0, 0, 0])
        mat003_plane_stress_update(p, d, 1.0, sig, back, epsp, work)
        assert abs(sig[2]) < 1e-12
    # after 2x the yield strain: sigma = SIGY + hardening; check the yield condition holds
    seq = np.sqrt(sig[0] ** 2 - sig[0] * sig[1] + sig[1] ** 2 + 3 * sig[3] ** 2)
    assert seq == pytest.approx(SIGY + EP * epsp[0], rel=1e-9)
    assert epsp[0] > 0


def test_erosion_at_failure_strain(tmp_path):
    # reference: single hexahedron in uniaxial stress (symmetry planes x=0, y=0, z=0; top pulled at v), log strain
    # ln(1 + v t / L); erosion when eps_p = FS, i.e. at total strain FS + sigma(FS)/E; tolerance 1 % on the time
    fs, v, length = 0.05, 1.0, 1.0
    m = ex.hex_block(1, 1, 1, length, length, length)
    ex.add_part(m, 1, ex.plastic_kinematic(1, RHO, E, NU, SIGY, ETAN, 1.0, fs=fs), ihq=5)
    xyz = m.node_xyz
    ex.add_spc(m, ex.add_node_set(m, 1, ex.nodes_where(m, xyz[:, 0] == 0)), (1, 0, 0))
    ex.add_spc(m, ex.add_node_set(m, 2, ex.nodes_where(m, xyz[:, 1] == 0)), (0, 1, 0))
    ex.add_spc(m, ex.add_node_set(m, 3, ex.nodes_where(m, xyz[:, 2] == 0)), (0, 0, 1))
    ex.add_node_set(m, 4, ex.nodes_where(m, xyz[:, 2] == length))
    ex.add_motion(m, 4, 3, ex.add_curve(m, 1, [0, 0.01, 1], [0, v, v]))  # short ramp to avoid a shock
    ex.add_controls(m, 0.08)
    sim = Simulation(m)
    sim.run(tmp_path)
    er = pd.read_csv(tmp_path / "eroded.csv")
    assert list(er.element) == [1] and list(er.part) == [1]
    eps_fail = fs + (SIGY + EP * fs) / E
    # displacement with the ramp: v (t - 0.005) for t > 0.01
    t_fail = length * (np.exp(eps_fail) - 1) / v + 0.005
    assert er.time.iloc[0] == pytest.approx(t_fail, rel=0.01)
    gl = pd.read_csv(tmp_path / "glstat.csv")
    assert gl.eroded_internal.iloc[-1] > 0 and gl.eroded_elements.iloc[-1] == 1


@pytest.mark.parametrize("plane_stress", [False, True])
def test_elastic_shortcut_is_the_return_mapping_bit_for_bit(plane_stress):
    """The element kernels update a point whose trial stress stays under the rate-independent yield stress with
    the scalar steps (elastic_trial / plane_stress_elastic_trial, filtered_rate of effective_rate) instead of the
    return mapping: on such points the two must agree exactly (stresses, filtered rate, thickness rate), or the
    kernels' results would depend on which path a point took."""
    from ribwork.solver.materials import P_BETA, P_EP, P_G, P_LAM, P_RATE_WINDOW, P_SIGY
    from ribwork.solver.materials.mat003 import (effective_rate, elastic_trial, filtered_rate,
                                                 mat003_plane_stress_update_at, mat003_update_at,
                                                 plane_stress_elastic_trial)

    p = material_row(ex.plastic_kinematic(1, 2e-6, 14.7, 0.3, 0.0939, 1.665, 0.0, 0.0025, 7.0, 0.0, 0.0))[1]
    mat_p = p.reshape(1, -1)
    rng = np.random.default_rng(11)
    n = 400
    sig = rng.normal(0.0, 0.04, (n, 6))
    back = rng.normal(0.0, 0.005, (n, 6))
    if plane_stress:
        sig[:, 2] = 0.0
    epsp = np.column_stack([np.zeros(n), rng.uniform(0.0, 0.05, n)])
    epsp[::7, 1] = 0.0  # a first step: the filter takes the instantaneous rate
    dt, work = 4.5e-4, np.zeros(13)
    shortcut = 0
    for i in range(n):
        d = rng.normal(0.0, 0.5, 6)
        s, b = sig[i].copy(), back[i]
        if plane_stress:
            seq, n0, n1, n3, n4, n5, dz = plane_stress_elastic_trial(
                p[P_LAM], p[P_G], dt, d[0], d[1], d[3], d[4], d[5], s[0], s[1], s[3], s[4], s[5], *b)
            fast = np.array([n0, n1, 0.0, n3, n4, n5])
            rate_d = (d[0], d[1], dz, d[3], d[4], d[5])
        else:
            *fast, seq = elastic_trial(p[P_LAM], p[P_G], dt, *d, *s, *b)
            fast, dz, rate_d = np.array(fast), d[2], tuple(d)
        rate = filtered_rate(epsp[i, 1], effective_rate(*rate_d), dt, p[P_RATE_WINDOW])
        if plane_stress:
            mat003_plane_stress_update_at(mat_p, 0, d, dt, sig, back, epsp, i, work)
        else:
            mat003_update_at(mat_p, 0, d, dt, sig, back, epsp, i)
        if seq <= p[P_SIGY] + p[P_BETA] * p[P_EP] * 0.0:
            shortcut += 1
            assert epsp[i, 0] == 0.0
            assert np.array_equal(sig[i], fast) and epsp[i, 1] == rate and d[2] == dz
    assert 0.1 * n < shortcut < 0.9 * n  # both paths taken
