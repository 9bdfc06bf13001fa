parameterization: benchmark  # the set of symbols
parameters: example  # the name of this set of values
rider: True  # the rider is lumped into the rear frame
description: |
        A made-up city bicycle with a rider, for bikecore's tests; written in
        the layout of BicycleParameters' parameter set files.
values:
        IBxx: 10.0
        IBxz: -1.5
        IByy: 12.0
        IBzz: 3.0
        IFxx: 0.085
        IFyy: 0.15
        IHxx: 0.25
        IHxz: -0.07
        IHyy: 0.24
        IHzz: 0.09
        IRxx: 0.09
        IRyy: 0.15
        c: 0.07
        g: 9.81
        lam: 0.35
        mB: 90.0
        mF: 2.1
        mH: 3.5
        mR: 3.2
        rF: 0.345
        rR: 0.34
        v: 4.5
        w: 1.12
        xB: 0.32
        xH: 0.87
        zB: -1.0
        zH: -0.75
