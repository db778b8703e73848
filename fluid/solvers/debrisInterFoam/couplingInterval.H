/*---------------------------------------------------------------------------*\
Class
    Foam::couplingInterval

Description
    The coupled solver's interval from one DEM exchange to the next, its state explicit: the
    target time, epsf at both ends (ramped linearly between them over the fluid steps, so that
    d(epsf)/dt is the DEM's rate), the STEP's flags, and the fluid steps and wall time spent.
    Fluid steps split what remains of the interval into equal steps no longer than the
    Courant step, so that the last one lands on the target.

\*---------------------------------------------------------------------------*/

#ifndef couplingInterval_H
#define couplingInterval_H

#include "scalarField.H"
#include <cmath>
#include <cstdint>

namespace Foam
{

class couplingInterval
{
    scalar tStart_;
    scalar tTarget_;
    scalarField epsfStart_;
    scalarField epsfEnd_;
    uint32_t flags_;
    bool waiting_;       // over (or not begun): the next STEP begins another
    bool begun_;         // a STEP was received: its RESULT is owed when the interval is over
    bool landing_;       // the current fluid step is the interval's last
    label nFluidSteps_;
    scalar fluidWallSec_;

public:

    couplingInterval(scalar t, const scalarField& epsf)
    :
        tStart_(t), tTarget_(t), epsfStart_(epsf), epsfEnd_(epsf), flags_(0),
        waiting_(true), begun_(false), landing_(false), nFluidSteps_(0), fluidWallSec_(0)
    {}

    bool waiting() const { return waiting_; }
    bool resultOwed() const { return begun_; }
    uint32_t flags() const { return flags_; }
    label nFluidSteps() const { return nFluidSteps_; }
    scalar fluidWallSec() const { return fluidWallSec_; }
    scalar target() const { return tTarget_; }
    bool landing() const { return landing_; }

    //- From now to targetTime, epsf from epsfNow to epsfTarget; ramp false: epsfTarget from now on
    void begin
    (
        scalar now, const scalarField& epsfNow, const scalarField& epsfTarget, scalar targetTime,
        uint32_t flags, bool ramp
    )
    {
        tStart_ = now;
        tTarget_ = targetTime;
        epsfStart_ = ramp ? epsfNow : epsfTarget;
        epsfEnd_ = epsfTarget;
        flags_ = flags;
        waiting_ = false;
        begun_ = true;
        nFluidSteps_ = 0;
        fluidWallSec_ = 0;
    }

    //- The next fluid step from time now, no longer than dtFree
    scalar subStep(scalar now, scalar dtFree)
    {
        const scalar remaining = tTarget_ - now;
        const label nSub = max(label(1), label(std::ceil(remaining/dtFree*(1.0 - 1e-10))));
        landing_ = (nSub == 1);
        return remaining/nSub;
    }

    //- epsf at time t of the interval
    tmp<scalarField> epsfAt(scalar t) const
    {
        const scalar frac = (t - tStart_)/(tTarget_ - tStart_);
        return epsfStart_ + frac*(epsfEnd_ - epsfStart_);
    }

    //- A fluid step is done; the landing one ends the interval
    void stepDone(scalar wallSec)
    {
        ++nFluidSteps_;
        fluidWallSec_ += wallSec;
        if (landing_)
        {
            waiting_ = true;
        }
    }
};

} // End namespace Foam

#endif
