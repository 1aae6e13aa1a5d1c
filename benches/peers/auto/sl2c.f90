!----------------------------------------------------------------------
! sl2c: two-cluster states of N mean-coupled Stuart-Landau oscillators
!       (clusterfold peer benchmark, benches/peers/auto/)
!
! Complex model, k = 1..N, <W> the mean:
!   dW_k/dt = W_k - (1 + i c2)|W_k|^2 W_k + (alpha + i beta)(<W> - W_k)
! Two clusters, N - x units at W_1 and x units at W_2, weights
! w1 = (N - x)/N and w2 = x/N = PAR(2):
!   dW_1/dt = W_1 - (1 + i c2)|W_1|^2 W_1 + (alpha + i beta) w2 (W_2 - W_1)
!   dW_2/dt = W_2 - (1 + i c2)|W_2|^2 W_2 + (alpha + i beta) w1 (W_1 - W_2)
! Cluster states rotate rigidly (relative equilibria). With W_j = R_j e^{i phi_j}
! and psi = phi_2 - phi_1 the S^1-reduced (polar) system below has them as
! equilibria:
!   R_1'  = R_1 - R_1^3 + w2 [alpha (R_2 cos psi - R_1) - beta R_2 sin psi]
!   R_2'  = R_2 - R_2^3 + w1 [alpha (R_1 cos psi - R_2) + beta R_1 sin psi]
!   psi'  = phi_2' - phi_1', where
!   phi_1' = -c2 R_1^2 + w2 [(alpha sin psi + beta cos psi) R_2/R_1 - beta]
!   phi_2' = -c2 R_2^2 + w1 [(beta cos psi - alpha sin psi) R_1/R_2 - beta]
! (R_j > 0). The rotation frequency of the state is phi_1' (= phi_2').
!
! U(1) = R_1, U(2) = R_2, U(3) = psi
! PAR(1) = beta, PAR(2) = w2, PAR(3) = alpha, PAR(4) = c2,
! PAR(5) = dR = R_1 - R_2 (computed in PVLS, only monitored)
!----------------------------------------------------------------------

SUBROUTINE FUNC(NDIM,U,ICP,PAR,IJAC,F,DFDU,DFDP)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, ICP(*), IJAC
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(OUT) :: F(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: DFDU(NDIM,NDIM), DFDP(NDIM,*)

  DOUBLE PRECISION R1, R2, PS, BETA, W2, W1, ALPHA, C2, CS, SN
  DOUBLE PRECISION P1, P2, Q1, Q2

  R1 = U(1)
  R2 = U(2)
  PS = U(3)
  BETA = PAR(1)
  W2 = PAR(2)
  ALPHA = PAR(3)
  C2 = PAR(4)
  W1 = 1.0D0 - W2
  CS = COS(PS)
  SN = SIN(PS)

  ! Q1 = alpha sin psi + beta cos psi, Q2 = beta cos psi - alpha sin psi
  Q1 = ALPHA*SN + BETA*CS
  Q2 = BETA*CS - ALPHA*SN
  P1 = -C2*R1**2 + W2*(Q1*R2/R1 - BETA)
  P2 = -C2*R2**2 + W1*(Q2*R1/R2 - BETA)

  F(1) = R1 - R1**3 + W2*(ALPHA*(R2*CS - R1) - BETA*R2*SN)
  F(2) = R2 - R2**3 + W1*(ALPHA*(R1*CS - R2) + BETA*R1*SN)
  F(3) = P2 - P1

  IF (IJAC == 0) RETURN

  DFDU(1,1) = 1.0D0 - 3.0D0*R1**2 - W2*ALPHA
  DFDU(1,2) = W2*(ALPHA*CS - BETA*SN)
  DFDU(1,3) = -W2*R2*(ALPHA*SN + BETA*CS)

  DFDU(2,1) = W1*(ALPHA*CS + BETA*SN)
  DFDU(2,2) = 1.0D0 - 3.0D0*R2**2 - W1*ALPHA
  DFDU(2,3) = W1*R1*(BETA*CS - ALPHA*SN)

  ! d(P2 - P1); dQ1/dpsi = alpha cos - beta sin, dQ2/dpsi = -beta sin - alpha cos
  DFDU(3,1) = W1*Q2/R2 - (-2.0D0*C2*R1 - W2*Q1*R2/R1**2)
  DFDU(3,2) = (-2.0D0*C2*R2 - W1*Q2*R1/R2**2) - W2*Q1/R1
  DFDU(3,3) = W1*(-BETA*SN - ALPHA*CS)*R1/R2 - W2*(ALPHA*CS - BETA*SN)*R2/R1

  IF (IJAC == 1) RETURN

  ! derivatives with respect to beta (the only continuation parameter used)
  DFDP(1,1) = -W2*R2*SN
  DFDP(2,1) = W1*R1*SN
  DFDP(3,1) = W1*(CS*R1/R2 - 1.0D0) - W2*(CS*R2/R1 - 1.0D0)
  ! ... and with respect to w2 (w1 = 1 - w2)
  DFDP(1,2) = ALPHA*(R2*CS - R1) - BETA*R2*SN
  DFDP(2,2) = -(ALPHA*(R1*CS - R2) + BETA*R1*SN)
  DFDP(3,2) = -(Q2*R1/R2 - BETA) - (Q1*R2/R1 - BETA)
END SUBROUTINE FUNC

SUBROUTINE STPNT(NDIM,U,PAR,T)
  ! The synchronized state R_1 = R_2 = 1, psi = 0 (a solution for every beta),
  ! at the lower end beta = -4 of the scanned range.
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(INOUT) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(IN) :: T

  PAR(1) = -4.0D0      ! beta
  PAR(2) = 1.0D0/16.0D0 ! w2 = x/N (the driver overrides it per x)
  PAR(3) = 1.12D0      ! alpha
  PAR(4) = 2.0D0       ! c2

  U(1) = 1.0D0
  U(2) = 1.0D0
  U(3) = 0.0D0
END SUBROUTINE STPNT

SUBROUTINE BCND
END SUBROUTINE BCND

SUBROUTINE ICND
END SUBROUTINE ICND

SUBROUTINE FOPT
END SUBROUTINE FOPT

SUBROUTINE PVLS(NDIM,U,PAR)
  ! PAR(5) = dR = R_1 - R_2, the amplitude difference of the clusters. It vanishes
  ! on the synchronized state and has one sign along each half of a two-cluster
  ! branch between its two branch points, so the driver stops a half-branch
  ! with UZSTOP on dR = +-1e-4, just before it returns to the synchronized
  ! state, instead of by locating that (singular) branch point.
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: PAR(*)

  PAR(5) = U(1) - U(2)
END SUBROUTINE PVLS
