!----------------------------------------------------------------------
! bru2: two mean-coupled Brusselators (clusterfold peer benchmark,
!       benches/peers/auto/, periodic orbits)
!
!   x_k' = a - (b + 1) x_k + x_k^2 y_k + kx (<x> - x_k)
!   y_k' = b x_k - x_k^2 y_k + ky (<y> - y_k),        k = 1, 2,
! <.> the mean of the two units. The synchronized equilibrium is
! x_k = a, y_k = b / a for every b; it has a Hopf point at b = 1 + a^2
! (the units oscillate together) and, where the trace of
! J - diag(kx, ky) vanishes, at b = 1 + a^2 + kx + ky a second one whose
! eigenvector has x_1 - x_2 != 0 (the units oscillate half a period apart).
!
! U(1) = x_1, U(2) = y_1, U(3) = x_2, U(4) = y_2
! PAR(1) = b, PAR(2) = a, PAR(3) = kx, PAR(4) = ky, PAR(11) = period
!----------------------------------------------------------------------

SUBROUTINE FUNC(NDIM,U,ICP,PAR,IJAC,F,DFDU,DFDP)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, ICP(*), IJAC
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(OUT) :: F(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: DFDU(NDIM,NDIM), DFDP(NDIM,*)

  DOUBLE PRECISION B, A, KX, KY, MX, MY
  INTEGER K, I

  B = PAR(1)
  A = PAR(2)
  KX = PAR(3)
  KY = PAR(4)
  MX = 0.5D0*(U(1) + U(3))
  MY = 0.5D0*(U(2) + U(4))

  DO K = 0, 1
    I = 2*K + 1
    F(I) = A - (B + 1.0D0)*U(I) + U(I)**2*U(I+1) + KX*(MX - U(I))
    F(I+1) = B*U(I) - U(I)**2*U(I+1) + KY*(MY - U(I+1))
  END DO

  IF (IJAC == 0) RETURN

  DFDU(:,:) = 0.0D0
  DO K = 0, 1
    I = 2*K + 1
    ! the coupling: 1/2 of kx (ky) to both units' x (y)
    DFDU(I,1) = 0.5D0*KX
    DFDU(I,3) = 0.5D0*KX
    DFDU(I+1,2) = 0.5D0*KY
    DFDU(I+1,4) = 0.5D0*KY
    DFDU(I,I) = DFDU(I,I) - (B + 1.0D0) + 2.0D0*U(I)*U(I+1) - KX
    DFDU(I,I+1) = DFDU(I,I+1) + U(I)**2
    DFDU(I+1,I) = DFDU(I+1,I) + B - 2.0D0*U(I)*U(I+1)
    DFDU(I+1,I+1) = DFDU(I+1,I+1) - U(I)**2 - KY
  END DO

  IF (IJAC == 1) RETURN

  ! derivatives with respect to b (the only continuation parameter used)
  DO K = 0, 1
    I = 2*K + 1
    DFDP(I,1) = -U(I)
    DFDP(I+1,1) = U(I)
  END DO
END SUBROUTINE FUNC

SUBROUTINE STPNT(NDIM,U,PAR,T)
  ! The synchronized equilibrium (a, b / a) for both units at b = 1.8,
  ! a = 1.3, kx = -0.5, ky = 0.
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(INOUT) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(IN) :: T

  PAR(1) = 1.8D0
  PAR(2) = 1.3D0
  PAR(3) = -0.5D0
  PAR(4) = 0.0D0

  U(1) = PAR(2)
  U(2) = PAR(1)/PAR(2)
  U(3) = PAR(2)
  U(4) = PAR(1)/PAR(2)
END SUBROUTINE STPNT

SUBROUTINE BCND
END SUBROUTINE BCND

SUBROUTINE ICND
END SUBROUTINE ICND

SUBROUTINE FOPT
END SUBROUTINE FOPT

SUBROUTINE PVLS
END SUBROUTINE PVLS
