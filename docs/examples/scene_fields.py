"""Scenes: a preset with fields changed through nested dictionaries, and a refused value."""
import pysed

scene = pysed.scenes.paper_water(
    shields=0.3, size="small",
    bed={"thickness": 5.0, "contact": {"friction": 0.6}},
    fluid={"dz": 0.2, "closure": {"gamma": 0.25}},    # r_c unset (nan): calibrated for this gamma
    simulation={"time_step_fraction": 1 / 30},
)
print(scene.fluid.closure.gamma, scene.fluid.closure.r_c, scene.bed.contact.friction)

try:
    pysed.scenes.paper_water(shields=0.3, fluid={"dz": -1.0}).validate()
except pysed.ParameterError as err:
    print("refused:", err)  # names the field, its value and the allowed range
