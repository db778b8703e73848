/*---------------------------------------------------------------------------*\
Class
    Foam::debrisCoupling

Description
    The solver's end of the binary coupling protocol (fluid/PROTOCOL.md): a Unix domain socket
    opened by the Python side, framed messages with a versioned 24-byte header, every size
    checked. Serial runs only. Any protocol violation ends the solver with a FatalError (after
    a best-effort ERROR message to the peer), so that neither side waits on a broken stream.

\*---------------------------------------------------------------------------*/

#ifndef debrisCoupling_H
#define debrisCoupling_H

#include "fvMesh.H"
#include "volFields.H"
#include <cstdint>
#include <string>
#include <vector>
#include <sys/uio.h>

namespace Foam
{

class debrisCoupling
{
public:

    // Protocol constants (PROTOCOL.md)
    static constexpr uint32_t magic = 0x46495244u;   // bytes "DRIF" on the wire
    static constexpr uint32_t version = 1u;

    enum msgType : uint32_t
    {
        HELLO = 1,    // solver -> python: mesh
        STEP = 2,     // python -> solver: exchange fields and target time
        RESULT = 3,   // solver -> python: fluid fields at the target time
        STOP = 4,     // python -> solver: finish
        ERROR = 5,    // solver -> python: text, then the solver exits
        BYE = 6       // solver -> python: acknowledges STOP
    };

    enum stepFlags : uint32_t
    {
        WRITE_FIELDS = 1u,   // write the time directory at the end of this step
        SET_EPSF = 2u        // take epsf as the value at the start as well (no d(epsf)/dt)
    };

    //- What a STEP message carries
    struct stepData
    {
        double targetTime;
        uint32_t flags;
        scalarField epsf;
        scalarField Ksl;
        vectorField Us;
    };

private:

    const fvMesh& mesh_;
    int fd_;
    const label nCells_;

    void writeAll(const void* buf, size_t n);
    void writeAllV(std::vector<iovec>& iov);
    void readAll(void* buf, size_t n);
    void sendMessage(uint32_t type, uint32_t flags, const std::vector<char>& payload);

public:

    //- Connect to the listening socket at socketPath; timeoutSec > 0 bounds every read
    debrisCoupling(const fvMesh& mesh, const fileName& socketPath, scalar timeoutSec);

    ~debrisCoupling();

    //- Handshake: cell count, centres, volumes, start time
    void sendHello(scalar time);

    //- Wait for the next message; true and data for STEP, false for STOP
    bool receive(stepData& data, uint32_t& stopFlags);

    //- Check a STEP against the current time and the fields' ranges (fail() on a bad value)
    //  and clip its epsf to [epsfMin, 1]
    void checkStep(stepData& data, scalar now, scalar epsfMin);

    //- Fields at the time reached
    void sendResult
    (
        scalar time,
        label nFluidSteps,
        scalar fluidWallSec,
        const volVectorField& U,
        const volScalarField& alpha,
        const volScalarField& p,
        const volScalarField& p_rgh,
        const volVectorField& gradp
    );

    void sendBye();

    //- Best-effort ERROR to the peer, then FatalError with the same text
    [[noreturn]] void fail(const std::string& msg);
};

} // End namespace Foam

#endif
