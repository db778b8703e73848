"""The ground floor: what every package may import and which imports none of them.

    validate     ParameterError and the range/choice checks
    registry     Registry: a named model family, filled by its provider module
    families     the families (drag laws, porosity methods, barrier types, ...) and their defaults
    constants    physical constants and shared formulas
    geometry, materials, debris, fluid, scene
                 the frozen descriptions a scene is made of, each default written once
    host         what a benchmark or a reference records about the machine (CPU, stolen time)
"""
