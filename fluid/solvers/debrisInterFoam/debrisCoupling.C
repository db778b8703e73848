#include "debrisCoupling.H"

#include <sys/socket.h>
#include <sys/uio.h>
#include <sys/un.h>
#include <sys/time.h>
#include <unistd.h>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <csignal>

namespace
{

// Header: magic, version, type, flags (uint32 each), payload length (uint64); little endian
struct header
{
    uint32_t magic;
    uint32_t version;
    uint32_t type;
    uint32_t flags;
    uint64_t length;
};
static_assert(sizeof(header) == 24, "protocol header must be 24 bytes");

template<class T>
void put(std::vector<char>& buf, const T& v)
{
    const char* c = reinterpret_cast<const char*>(&v);
    buf.insert(buf.end(), c, c + sizeof(T));
}

void putScalars(std::vector<char>& buf, const Foam::scalarField& f)
{
    const char* c = reinterpret_cast<const char*>(f.cdata());
    buf.insert(buf.end(), c, c + f.size()*sizeof(double));
}

void putVectors(std::vector<char>& buf, const Foam::vectorField& f)
{
    // Foam::vector is three contiguous doubles: cell-major x, y, z
    const char* c = reinterpret_cast<const char*>(f.cdata());
    buf.insert(buf.end(), c, c + f.size()*3*sizeof(double));
}

} // anonymous namespace


Foam::debrisCoupling::debrisCoupling
(
    const fvMesh& mesh,
    const fileName& socketPath,
    scalar timeoutSec
)
:
    mesh_(mesh),
    fd_(-1),
    nCells_(mesh.nCells())
{
    static_assert(sizeof(Foam::scalar) == sizeof(double), "double precision build required");
    static_assert(sizeof(Foam::vector) == 3*sizeof(double), "vector layout");

    if (Pstream::parRun())
    {
        FatalErrorInFunction
            << "coupled mode runs serial only (no -parallel)" << exit(FatalError);
    }

    // A peer that vanished must give EPIPE, not kill the solver silently
    std::signal(SIGPIPE, SIG_IGN);

    fd_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
    if (fd_ < 0)
    {
        FatalErrorInFunction << "socket(): " << std::strerror(errno) << exit(FatalError);
    }

    sockaddr_un addr;
    std::memset(&addr, 0, sizeof(addr));
    addr.sun_family = AF_UNIX;
    if (socketPath.size() >= sizeof(addr.sun_path))
    {
        FatalErrorInFunction
            << "socket path too long: " << socketPath << exit(FatalError);
    }
    std::strncpy(addr.sun_path, socketPath.c_str(), sizeof(addr.sun_path) - 1);

    if (::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0)
    {
        FatalErrorInFunction
            << "connect(" << socketPath << "): " << std::strerror(errno)
            << exit(FatalError);
    }

    // Whole messages fit in the kernel buffers (4 MB, the default net.core.wmem_max): a sender
    // never waits for the peer to drain a message, which saves a process switch per chunk
    {
        int bufBytes = 4*1024*1024;
        ::setsockopt(fd_, SOL_SOCKET, SO_SNDBUF, &bufBytes, sizeof(bufBytes));
        ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &bufBytes, sizeof(bufBytes));
    }

    if (timeoutSec > 0)
    {
        timeval tv;
        tv.tv_sec = static_cast<time_t>(timeoutSec);
        tv.tv_usec = static_cast<suseconds_t>((timeoutSec - tv.tv_sec)*1e6);
        ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    }

    Info<< "Coupling: connected to " << socketPath << nl << endl;
}


Foam::debrisCoupling::~debrisCoupling()
{
    if (fd_ >= 0)
    {
        ::close(fd_);
    }
}


void Foam::debrisCoupling::writeAll(const void* buf, size_t n)
{
    std::vector<iovec> iov{{const_cast<void*>(buf), n}};
    writeAllV(iov);
}


void Foam::debrisCoupling::writeAllV(std::vector<iovec>& iov)
{
    // gather-write straight from the fields' storage (no message buffer to assemble)
    size_t first = 0;
    while (first < iov.size())
    {
        msghdr msg;
        std::memset(&msg, 0, sizeof(msg));
        msg.msg_iov = iov.data() + first;
        msg.msg_iovlen = iov.size() - first;
        ssize_t w = ::sendmsg(fd_, &msg, MSG_NOSIGNAL);
        if (w < 0)
        {
            if (errno == EINTR) continue;
            const int e = errno;
            ::close(fd_);
            fd_ = -1;
            FatalErrorInFunction
                << "coupling socket write failed: " << std::strerror(e) << exit(FatalError);
        }
        // skip what went out, resume inside a partly sent piece
        while (first < iov.size() && size_t(w) >= iov[first].iov_len)
        {
            w -= ssize_t(iov[first].iov_len);
            ++first;
        }
        if (first < iov.size() && w > 0)
        {
            iov[first].iov_base = static_cast<char*>(iov[first].iov_base) + w;
            iov[first].iov_len -= size_t(w);
        }
    }
}


void Foam::debrisCoupling::readAll(void* buf, size_t n)
{
    char* c = static_cast<char*>(buf);
    while (n > 0)
    {
        const ssize_t r = ::recv(fd_, c, n, 0);
        if (r == 0)
        {
            ::close(fd_);
            fd_ = -1;
            FatalErrorInFunction
                << "coupling socket closed by the Python side" << exit(FatalError);
        }
        if (r < 0)
        {
            if (errno == EINTR) continue;
            const int e = errno;
            if (e == EAGAIN || e == EWOULDBLOCK)
            {
                fail("timed out waiting for the Python side");
            }
            ::close(fd_);
            fd_ = -1;
            FatalErrorInFunction
                << "coupling socket read failed: " << std::strerror(e) << exit(FatalError);
        }
        c += r;
        n -= size_t(r);
    }
}


void Foam::debrisCoupling::sendMessage
(
    uint32_t type,
    uint32_t flags,
    const std::vector<char>& payload
)
{
    header h{magic, version, type, flags, uint64_t(payload.size())};
    writeAll(&h, sizeof(h));
    if (!payload.empty())
    {
        writeAll(payload.data(), payload.size());
    }
}


void Foam::debrisCoupling::sendHello(scalar time)
{
    std::vector<char> buf;
    buf.reserve(16 + 32*size_t(nCells_));
    put(buf, int64_t(nCells_));
    put(buf, double(time));
    putVectors(buf, mesh_.C().primitiveField());
    putScalars(buf, mesh_.V().field());
    sendMessage(HELLO, 0, buf);
}


bool Foam::debrisCoupling::receive(stepData& data, uint32_t& stopFlags)
{
    header h;
    readAll(&h, sizeof(h));

    if (h.magic != magic)
    {
        fail("malformed message: bad magic " + std::to_string(h.magic));
    }
    if (h.version != version)
    {
        fail
        (
            "malformed message: protocol version " + std::to_string(h.version)
          + ", solver speaks " + std::to_string(version)
        );
    }

    if (h.type == STOP)
    {
        if (h.length != 0)
        {
            fail("malformed message: STOP with a payload of " + std::to_string(h.length));
        }
        stopFlags = h.flags;
        return false;
    }

    if (h.type != STEP)
    {
        fail("malformed message: unexpected type " + std::to_string(h.type));
    }

    const uint64_t n = uint64_t(nCells_);
    const uint64_t expected = 16 + 40*n;
    if (h.length != expected)
    {
        fail
        (
            "malformed message: STEP payload of " + std::to_string(h.length)
          + " bytes, expected " + std::to_string(expected) + " for "
          + std::to_string(n) + " cells"
        );
    }

    uint32_t pad;
    readAll(&data.targetTime, sizeof(double));
    readAll(&data.flags, sizeof(uint32_t));
    readAll(&pad, sizeof(uint32_t));
    data.flags |= h.flags;

    data.epsf.setSize(nCells_);
    data.Ksl.setSize(nCells_);
    data.Us.setSize(nCells_);
    readAll(data.epsf.data(), n*sizeof(double));
    readAll(data.Ksl.data(), n*sizeof(double));
    readAll(data.Us.data(), 3*n*sizeof(double));

    if (!std::isfinite(data.targetTime))
    {
        fail("malformed message: target time is not finite");
    }
    return true;
}


void Foam::debrisCoupling::sendResult
(
    scalar time,
    label nFluidSteps,
    scalar fluidWallSec,
    const volVectorField& U,
    const volScalarField& alpha,
    const volScalarField& p,
    const volScalarField& p_rgh,
    const volVectorField& gradp
)
{
    const size_t n = size_t(nCells_);
    struct
    {
        double time;
        int64_t nSteps;
        double wall;
    } head{double(time), int64_t(nFluidSteps), double(fluidWallSec)};
    static_assert(sizeof(head) == 24, "RESULT prefix must be 24 bytes");

    header h{magic, version, RESULT, 0, uint64_t(24 + 72*n)};

    auto piece = [](const void* ptr, size_t bytes)
    {
        return iovec{const_cast<void*>(ptr), bytes};
    };
    std::vector<iovec> iov
    {
        piece(&h, sizeof(h)),
        piece(&head, sizeof(head)),
        piece(U.primitiveField().cdata(), 3*n*sizeof(double)),
        piece(alpha.primitiveField().cdata(), n*sizeof(double)),
        piece(p.primitiveField().cdata(), n*sizeof(double)),
        piece(p_rgh.primitiveField().cdata(), n*sizeof(double)),
        piece(gradp.primitiveField().cdata(), 3*n*sizeof(double))
    };
    writeAllV(iov);
}


void Foam::debrisCoupling::sendBye()
{
    sendMessage(BYE, 0, std::vector<char>());
}


void Foam::debrisCoupling::fail(const std::string& msg)
{
    if (fd_ >= 0)
    {
        header h{magic, version, ERROR, 0, uint64_t(msg.size())};
        // best effort: ignore failures, the FatalError below is what matters
        ::send(fd_, &h, sizeof(h), MSG_NOSIGNAL);
        ::send(fd_, msg.data(), msg.size(), MSG_NOSIGNAL);
        ::close(fd_);
        fd_ = -1;
    }
    FatalErrorInFunction << "debrisInterFoam coupling: " << msg.c_str() << exit(FatalError);
    std::abort();   // not reached: FatalError exits
}


void Foam::debrisCoupling::checkStep(stepData& data, scalar now, scalar epsfMin)
{
    if (!(data.targetTime > now + 1e-12*max(scalar(1), mag(now))))
    {
        fail
        (
            "STEP target time " + std::to_string(data.targetTime)
          + " is not after the current time " + std::to_string(now)
        );
    }
    forAll(data.epsf, celli)
    {
        const scalar e = data.epsf[celli];
        const scalar k = data.Ksl[celli];
        const vector& u = data.Us[celli];
        if (!(e > 0 && e <= 1.0 + 1e-12))
        {
            fail
            (
                "epsf = " + std::to_string(e) + " in cell " + std::to_string(celli)
              + ": allowed range is (0, 1]"
            );
        }
        if (!(k >= 0) || !std::isfinite(k))
        {
            fail
            (
                "Ksl = " + std::to_string(k) + " in cell " + std::to_string(celli)
              + ": must be finite and >= 0"
            );
        }
        if (!std::isfinite(u.x()) || !std::isfinite(u.y()) || !std::isfinite(u.z()))
        {
            fail("Us not finite in cell " + std::to_string(celli));
        }
        data.epsf[celli] = min(max(e, epsfMin), scalar(1));
    }
}
