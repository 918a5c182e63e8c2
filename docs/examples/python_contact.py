"""Prototyping a contact law's normal force in Python, then checking the C++ law against it.

1. The paper's spring-dashpot written as a Python force law: its collision has the analytic
   restitution and contact time, and the C++ "linear" law in a simulation gives the same numbers.
2. A new law, Kuwabara & Kono's viscoelastic Hertz contact, as a prototype: its restitution falls
   with the impact speed as 1 - e ~ v^(1/5) (Brilliantov et al. 1996), which no built-in law does.
   Its C++ version is the worked example "hertz-kuwabara-kono" (docs/examples/cpp/).
"""
import math

import pysed
from pysed.contact import binary_collision, simulated_collision

# 1. The linear spring-dashpot (k_n = 5000, gamma_n = 4.7), two mean grains (m* = 0.5) at 1 sqrt(g d).
k, gamma, m_eff = 5000.0, 4.7, 0.5
prototype = binary_collision(lambda delta, rate, r_eff: k * delta + gamma * rate, speed=1.0, m_eff=m_eff)
w0, eta = math.sqrt(k / m_eff), gamma / (2 * m_eff)
t_c = math.pi / math.sqrt(w0 ** 2 - eta ** 2)
print(f"prototype: e = {prototype.restitution:.5f}, t_c = {prototype.contact_time:.5f}")
print(f"analytic:  e = {math.exp(-eta * t_c):.5f}, t_c = {t_c:.5f}")
assert abs(prototype.restitution - math.exp(-eta * t_c)) < 1e-4
assert abs(prototype.contact_time - t_c) < 1e-4 * t_c

simulated = simulated_collision(1.0, law="linear", normal_stiffness=k, normal_damping=gamma)
print(f"C++ law:   e = {simulated.restitution:.5f}, t_c = {simulated.contact_time:.5f}")
assert abs(simulated.restitution - prototype.restitution) < 2e-3
assert abs(simulated.contact_time - prototype.contact_time) < 5e-3 * t_c

# 2. Kuwabara & Kono: F = (4/3) E* sqrt(R*) (delta^(3/2) + (3/2) A delta^(1/2) d(delta)/dt).
e_eff, dissipation_time = 2e5 / (2 * (1 - 0.3 ** 2)), 2e-4  # E* [m g/d^2], A [sqrt(d/g)]


def kuwabara_kono(delta, rate, r_eff):
    return 4 / 3 * e_eff * math.sqrt(r_eff) * (delta ** 1.5 + 1.5 * dissipation_time * math.sqrt(delta) * rate)


e = {v: binary_collision(kuwabara_kono, speed=v, steps_per_contact=1000).restitution for v in (0.25, 8.0)}
print("Kuwabara-Kono: e(0.25) = {:.4f}, e(8) = {:.4f}".format(e[0.25], e[8.0]))
ratio = (1 - e[8.0]) / (1 - e[0.25])
print(f"(1 - e(8)) / (1 - e(0.25)) = {ratio:.3f}; weak dissipation: 32^(1/5) = 2")
assert abs(ratio - 2.0) < 0.1
assert set(pysed.contact.names()) >= {"linear", "hertz-mindlin"}
