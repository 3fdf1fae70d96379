"""The stateful hypothesis suite of the gate (G1–G9 on random runs; profile via ARGUS_HYPOTHESIS_PROFILE)."""

from argus_kernel.properties.gate_machine import GateMachine

TestGateMachine_G1_G9 = GateMachine.TestCase
